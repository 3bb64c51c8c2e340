//! The closed form's maps with the band scan on the GPU (`shaders/map_closed_form.wgsl`, a
//! compute shader, f32), for a map that must come quickly (an interactive view, a large study);
//! `study::map::compute` stays the reference.
//!
//! How it works: the CPU computes each cell's coefficients (f64, then f32), the GPU runs the
//! same log-spaced scan of the band as the CPU (`study::band_scan`): the quartic's largest root,
//! the objective's figure, golden section between the best point's neighbours, and a search for
//! jump regions between the scan's points. The CPU then polishes each answer by Brent's method
//! in f64 within 3·10⁻³ of the GPU's γ, checks the GPU's figure against its own (cells that
//! disagree beyond 10⁻⁴ are recomputed on the CPU) and confirms it with the solver's
//! `solve_at`, as the CPU path does. Cells with a jump region, two maxima too close to tell
//! apart in f32, a non-finite figure or a refused root are computed on the CPU from scratch. So a cell
//! agrees with the objective computed alone to round-off, though not bit for bit (its γ comes
//! from another search).

use rayon::prelude::*;

use crate::model::closed_form::ClosedForm;
use crate::model::closed_form::Roots;
use crate::model::grid::SCAN_POINTS;
use crate::model::grid::Solver;
use crate::numerics::control::Control;
use crate::numerics::search::brent_min;
use crate::study::band_scan::{FastScan, LN_GAMMA_TOL};
use crate::study::map::{self, MapResult, MapSpec, Outcome, Shard};
use crate::study::objective::{Band, Evaluation, Flags, Objective};

/// Cells per dispatch: the unit of progress and of cancelling.
const CHUNK: usize = 16_384;
/// How far (relative in γ) the CPU's polish looks around the GPU's answer: f32 cannot tell
/// points apart on the flat top of a peak, so the GPU's γ is only good to a few 10⁻⁴.
const POLISH: f64 = 3e-3;

/// One cell's coefficients as the shader reads them.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuCell {
    n: f32,
    delta: f32,
    p1: f32,
    beta1: f32,
    z: f32,
    omega0: f32,
    phi_st: f32,
    torque: f32,
    pi_kappa: f32,
    pad: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    count: u32,
    points: u32,
    kind: u32,
    pad: u32,
    ln_min: f32,
    ln_max: f32,
    pad1: [f32; 2],
}

/// How much of a map the GPU answered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpuReport {
    pub cells: usize,
    /// Cells computed on the CPU instead (several maxima, jump regions, disagreement).
    pub on_cpu: usize,
}

/// A compute device and the scan's pipeline.
pub struct GpuMaps {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    name: String,
}

/// The shader's figure for an objective, or why the GPU path does not cover the map.
pub fn kind_of(spec: &MapSpec) -> Result<u32, String> {
    let study = &spec.study;
    if study.solver.resolve(&spec.base) != Solver::ClosedForm {
        return Err("the GPU path covers the closed form only (printed + microslip)".into());
    }
    if !matches!(study.band, Band::Range { .. }) {
        return Err("the GPU path covers objectives over a band, not at one γ".into());
    }
    if !study.limits.is_empty() {
        return Err("the GPU path covers objectives without limits (--subject-to)".into());
    }
    match study.objective {
        Objective::PeakA1 | Objective::GammaPeakA1 => Ok(0),
        Objective::PeakA2 => Ok(1),
        Objective::PeakTorqueRatio => Ok(2),
        Objective::WorkDiscs => Ok(3),
        Objective::PeakHeatDiscs => Ok(4),
        o => Err(format!(
            "the GPU path covers peak-a1, peak-a2, peak-torque-ratio, peak-heat-discs, \
             work-discs and gamma-peak-a1, not {}",
            o.name()
        )),
    }
}

fn layout_entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty,
        count: None,
    }
}

fn storage(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

impl GpuMaps {
    /// Opens a device that runs compute shaders; `Err` says why there is none.
    pub fn new() -> Result<GpuMaps, String> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| format!("no GPU adapter: {e}"))?;
        let info = adapter.get_info();
        let caps = adapter.get_downlevel_capabilities();
        if !caps.flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS) {
            return Err(format!("{} runs no compute shaders", info.name));
        }
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("damper-explorer maps"),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| format!("cannot open {}: {e}", info.name))?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("map_closed_form.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                include_str!("../../shaders/map_closed_form.wgsl").into(),
            ),
        });
        let uniform = wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size_of::<Params>() as u64),
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("map scan"),
            entries: &[
                layout_entry(0, storage(true)),
                layout_entry(1, storage(false)),
                layout_entry(2, uniform),
            ],
        });
        let pipeline_layout = crate::render::pipeline_layout(&device, "map scan", &layout);
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("map scan"),
            layout: Some(&pipeline_layout),
            module: &shader,
            entry_point: Some("scan"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!(
                "the map shader does not build on {}: {e}",
                info.name
            ));
        }
        Ok(GpuMaps {
            device,
            queue,
            pipeline,
            layout,
            name: format!("{} ({:?})", info.name, info.backend),
        })
    }

    /// Adapter name and backend.
    pub fn describe(&self) -> &str {
        &self.name
    }

    /// As `study::map::compute`, with the band scan on the GPU. `Err` where the GPU path does
    /// not cover the map ([`kind_of`]) or the GPU fails.
    pub fn compute(
        &self,
        spec: &MapSpec,
        shard: Shard,
        control: &Control,
        on_pass: &mut dyn FnMut(&MapResult),
    ) -> Result<(MapResult, Outcome, GpuReport), String> {
        let kind = kind_of(spec)?;
        let mut result = MapResult::empty(*spec, shard);
        control.begin((0..spec.cells()).filter(|&k| shard.holds(spec, k)).count());
        let mut report = GpuReport::default();
        for pass in map::passes(spec.x.n, spec.y.n) {
            let mine: Vec<usize> = pass.into_iter().filter(|&k| shard.holds(spec, k)).collect();
            for chunk in mine.chunks(CHUNK) {
                if control.cancelled() {
                    on_pass(&result);
                    return Ok((result, Outcome::Cancelled, report));
                }
                let cells: Vec<Option<GpuCell>> =
                    chunk.par_iter().map(|&k| coefficients(spec, k)).collect();
                let found = self.scan(kind, spec, &cells)?;
                let done: Vec<(usize, Evaluation, bool)> = chunk
                    .par_iter()
                    .zip(&cells)
                    .zip(&found)
                    .map(|((&k, cell), gpu)| {
                        let answer = cell.and_then(|_| finish(spec, k, *gpu));
                        let on_cpu = answer.is_none();
                        let e = answer.unwrap_or_else(|| spec.evaluate(k));
                        control.count(1);
                        (k, e, on_cpu)
                    })
                    .collect();
                for (k, e, on_cpu) in done {
                    report.cells += 1;
                    report.on_cpu += usize::from(on_cpu);
                    result.record(k, &e);
                }
            }
            on_pass(&result);
        }
        Ok((result, Outcome::Complete, report))
    }

    /// Runs the scan over `cells` (a cell without coefficients gets zeros and is ignored).
    fn scan(
        &self,
        kind: u32,
        spec: &MapSpec,
        cells: &[Option<GpuCell>],
    ) -> Result<Vec<[f32; 4]>, String> {
        use wgpu::util::DeviceExt;
        let Band::Range { min, max } = spec.study.band else {
            return Err("the GPU path covers objectives over a band".into());
        };
        let (d, q) = (&self.device, &self.queue);
        let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let data: Vec<GpuCell> = cells.iter().map(|c| c.unwrap_or_default()).collect();
        let input = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("map cells"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = (cells.len() * 16) as u64;
        let output = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("map answers"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("map readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let params = Params {
            count: cells.len() as u32,
            points: SCAN_POINTS as u32,
            kind,
            pad: 0,
            ln_min: min.ln() as f32,
            ln_max: max.ln() as f32,
            pad1: [0.0; 2],
        };
        let uniform = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("map scan params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("map scan"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: output.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: uniform.as_entire_binding(),
                },
            ],
        });
        let mut encoder = d.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("map scan"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups((cells.len() as u32).div_ceil(64), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
        let index = q.submit([encoder.finish()]);
        readback.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        d.poll(wgpu::PollType::Wait {
            submission_index: Some(index),
            timeout: None,
        })
        .map_err(|e| format!("waiting for the GPU failed: {e}"))?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!("the GPU scan failed: {e}"));
        }
        let view = readback
            .slice(..)
            .get_mapped_range()
            .map_err(|e| format!("reading the GPU's answers failed: {e}"))?;
        let out: Vec<[f32; 4]> = bytemuck::cast_slice(&view).to_vec();
        Ok(out)
    }
}

/// A cell's coefficients in f32; `None` where its parameters fail or do not fit in f32 (the
/// CPU computes that cell).
fn coefficients(spec: &MapSpec, k: usize) -> Option<GpuCell> {
    let (i, j) = spec.position(k);
    let p = spec.params_at(i, j).ok()?;
    let d = p.derived().ok()?;
    let c = GpuCell {
        n: d.n as f32,
        delta: (d.kappa / p.i2) as f32,
        p1: d.p1 as f32,
        beta1: (d.kappa / d.iz) as f32,
        z: d.z as f32,
        omega0: d.omega0 as f32,
        phi_st: d.phi_st as f32,
        torque: (1.0 / ((2.0 * d.eta3).sqrt() * d.ms)) as f32,
        pi_kappa: (std::f64::consts::PI * d.kappa) as f32,
        pad: [0.0; 3],
    };
    let all = [
        c.n, c.delta, c.p1, c.beta1, c.z, c.omega0, c.phi_st, c.torque, c.pi_kappa,
    ];
    all.iter()
        .all(|v| v.is_finite() && v.abs() > f32::MIN_POSITIVE)
        .then_some(c)
}

/// The cell's answer from the GPU's (ln γ, figure, status, best scan index): polished in f64,
/// checked, confirmed by the solver. `None`: the CPU computes the cell from scratch.
fn finish(spec: &MapSpec, k: usize, gpu: [f32; 4]) -> Option<Evaluation> {
    let [ln_gamma, figure, status, second] = gpu;
    if status != 0.0 || !(ln_gamma.is_finite() && figure.is_finite()) {
        return None;
    }
    // two maxima within f32's reach of each other: which is higher is the CPU's call
    if second.is_finite() && f64::from(second) >= f64::from(figure) * (1.0 - 1e-3) {
        return None;
    }
    let Band::Range { min, max } = spec.study.band else {
        return None;
    };
    let (i, j) = spec.position(k);
    let params = spec.params_at(i, j).ok()?;
    let fast = FastScan::new(
        ClosedForm::new(&params).ok()?,
        &params,
        spec.study.objective,
    );
    let g = f64::from(ln_gamma).exp().clamp(min, max);
    let (lo, hi) = ((g * (1.0 - POLISH)).max(min), (g * (1.0 + POLISH)).min(max));
    let mut roots = Roots::default();
    let found = brent_min(
        |t| {
            fast.value_near(t.exp(), &mut roots)
                .map_or(f64::INFINITY, |v| -v)
        },
        lo.ln(),
        hi.ln(),
        0.0,
        LN_GAMMA_TOL,
        40,
    );
    let (gp, vp) = (found.x.exp(), -found.value);
    if !vp.is_finite() || (f64::from(figure) - vp).abs() > 1e-4 * vp.abs() {
        return None;
    }
    // a polish that ends at its bracket's edge did not find the top: the CPU searches anew
    let margin = 0.02 * (hi.ln() - lo.ln());
    let inside = |e: f64| (found.x - e.ln()).abs() > margin;
    if (lo > min && !inside(lo)) || (hi < max && !inside(hi)) {
        return None;
    }
    // the polish never evaluates its bracket's ends: near an end of the band (within the
    // scan's first or last step) that end is a candidate itself
    let step = (max / min).powf(1.0 / (SCAN_POINTS - 1) as f64);
    let mut candidates = vec![(gp, vp)];
    for (end, near) in [(min, gp <= min * step), (max, gp >= max / step)] {
        if near {
            candidates.extend(fast.value_at(end).map(|v| (end, v)));
        }
    }
    let e = spec.study.confirm_candidates(&params, &candidates);
    (e.value.is_some() && !e.flags.contains(Flags::PARTIAL)).then_some(e)
}
