//! Issue 11's soak: the explorer rendered offscreen frame after frame (the window's code, egui,
//! egui-wgpu and our pipelines, on llvmpipe here) while its sliders move at random, the family
//! comes and goes and the γ range changes. Its resident memory must stay flat and the GPU must
//! report no validation error: every frame runs inside an error scope, and the device's
//! uncaptured-error handler counts (instead of panicking) whatever escapes one.
//!
//! In a binary of its own: the resident size is the process's, and other tests running beside
//! it in the same process would move it.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use damper_explorer::app::headless::{Rendering, Window};
use damper_explorer::app::state::{AppState, Family, SolverChoice};
use damper_explorer::format::units::{AmpUnit, XUnit};
use damper_explorer::model::params::GROUPS;
use damper_explorer::model::{Backbone, Coupling, Key};
use damper_explorer::render::Gpu;

mod common;
use common::Rng;

/// The process's resident set size [bytes], from /proc/self/status.
fn rss() -> usize {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux's /proc");
    let kb: usize = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("a VmRSS line");
    kb * 1024
}

/// A value of `key` anywhere on its slider (SI units), along its rail as the panel spaces it.
fn slider(r: &mut Rng, key: Key) -> f64 {
    let s = key.ui();
    let t = r.unit();
    let v = if s.log && s.min > 0.0 {
        (s.min.ln() + t * (s.max.ln() - s.min.ln())).exp()
    } else {
        s.min + t * (s.max - s.min)
    };
    v / s.factor
}

const KEYS_SHOWN: usize = 14;

fn any_key(r: &mut Rng) -> Key {
    let all: Vec<Key> = GROUPS
        .iter()
        .flat_map(|(_, ks)| ks.iter().copied())
        .collect();
    assert_eq!(all.len(), KEYS_SHOWN);
    all[r.below(all.len())]
}

/// One random move of the kind a user makes in the panel. The capped backbone with a mean
/// torque is left out: the explorer solves it by multi-harmonic balance on the UI thread, which
/// takes seconds a change (the ignored test below), and a soak of such frames would measure
/// that, not the frames.
fn random_move(r: &mut Rng, s: &mut AppState) {
    one_move(r, s);
    if s.params.backbone == Backbone::Capped {
        s.params.mm = 0.0;
        if s.family.as_ref().is_some_and(|f| f.key == "mm") {
            s.family = None;
        }
    }
}

fn one_move(r: &mut Rng, s: &mut AppState) {
    match r.below(10) {
        // a slider, most of the time
        0..=4 => {
            let k = any_key(r);
            *s.params.field_mut(k) = slider(r, k);
        }
        5 => {
            s.family = if s.family.is_some() && r.below(2) == 0 {
                None
            } else {
                let key = any_key(r);
                let n = 1 + r.below(5);
                Some(Family {
                    key: key.name().to_string(),
                    values: (0..n).map(|_| slider(r, key)).collect(),
                })
            };
        }
        6 => {
            // the γ fields' range, MIN below MAX, and the points
            let a = (1e-3f64.ln() + r.unit() * (1e3f64.ln() - 1e-3f64.ln())).exp();
            let b = (1e-3f64.ln() + r.unit() * (1e3f64.ln() - 1e-3f64.ln())).exp();
            if a != b {
                s.gamma_min = a.min(b);
                s.gamma_max = a.max(b);
            }
            s.gamma_points = 2 + r.below(600);
            s.log_gamma = r.below(2) == 0;
        }
        7 => {
            s.params.coupling = Coupling::ALL[r.below(2)];
            s.params.backbone = Backbone::ALL[r.below(2)];
        }
        8 => {
            s.x_unit = XUnit::ALL[r.below(3)];
            s.amp_unit = [AmpUnit::Ratio, AmpUnit::Microrad, AmpUnit::Degree][r.below(3)];
            s.log_amplitude = r.below(2) == 0;
            s.show_a1 = r.below(4) != 0;
            s.show_a2 = r.below(4) != 0;
        }
        _ => {
            s.selected_gamma = s.gamma_min + r.unit() * (s.gamma_max - s.gamma_min);
            s.dark = r.below(2) == 0;
        }
    }
}

struct Soak {
    frames: usize,
    seconds: f64,
    growth_mb: f64,
    peak_mb: f64,
}

/// `frames` frames at 320×200, a random move before every second one; the growth of the
/// resident size from the end of the warm-up (a tenth of the run, at least 200 frames) to the
/// end.
fn soak(frames: usize) -> Soak {
    let gpu = match Gpu::new() {
        Ok(g) => g,
        Err(e) => panic!("a GPU adapter (llvmpipe in CI): {e}"),
    };
    // the net catches: a buffer both mapped for reading and for writing is invalid
    let bad = wgpu::BufferDescriptor {
        label: Some("invalid on purpose"),
        size: 4,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::MAP_WRITE,
        mapped_at_creation: false,
    };
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let _ = gpu.device.create_buffer(&bad);
    assert!(
        pollster::block_on(scope.pop()).is_some(),
        "an error scope did not catch an invalid buffer"
    );
    let escaped = Arc::new(Mutex::new(Vec::<String>::new()));
    let log = escaped.clone();
    gpu.device.on_uncaptured_error(Arc::new(move |e| {
        log.lock().unwrap().push(e.to_string());
    }));
    let _ = gpu.device.create_buffer(&bad);
    assert_eq!(
        std::mem::take(&mut *escaped.lock().unwrap()).len(),
        1,
        "the handler did not count an error outside every scope"
    );
    // the first harmonic: the offscreen window solves in the frame, and this soaks the UI and the
    // renderer (a multi-harmonic solve on the worker is the next test's)
    let state = AppState {
        animate: true,
        solver: SolverChoice::legacy(),
        ..AppState::default()
    };
    let mut w = Window::new(&gpu, state, 320, 200, Rendering::AsWindow).expect("the window");
    let mut r = Rng::new(0x5eed_0011);
    let warm = (frames / 10).max(200).min(frames);
    let (mut base, mut peak) = (0usize, 0usize);
    let t = Instant::now();
    for i in 0..frames {
        if i % 2 == 0 {
            random_move(&mut r, &mut w.explorer.state);
        }
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let t_frame = Instant::now();
        let frame = w.frame(&gpu);
        if std::env::var_os("SOAK_VERBOSE").is_some() && t_frame.elapsed().as_secs_f64() > 0.05 {
            let link = damper_explorer::app::link::encode(&w.explorer.state);
            eprintln!("frame {i}: {:?} {link}", t_frame.elapsed());
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            panic!("frame {i}: GPU validation error: {e}");
        }
        if let Err(e) = frame {
            panic!("frame {i}: {e}");
        }
        if i + 1 == warm {
            base = rss();
        }
        if i + 1 >= warm && (i % 100 == 0 || i + 1 == frames) {
            peak = peak.max(rss());
        }
    }
    let seconds = t.elapsed().as_secs_f64();
    let end = rss();
    let escaped = escaped.lock().unwrap();
    assert!(
        escaped.is_empty(),
        "GPU errors escaped a scope: {escaped:?}"
    );
    // the moves reached the explorer: it solved and drew what they asked for
    assert!(w.explorer.resonance_plot().is_some());
    let mb = |b: usize| b as f64 / (1 << 20) as f64;
    let s = Soak {
        frames,
        seconds,
        growth_mb: mb(end) - mb(base),
        peak_mb: mb(peak.max(end)),
    };
    eprintln!(
        "soak: {} frames in {:.1} s ({:.2} ms a frame), resident {:.1} MB after the warm-up, \
         {:.1} MB at the end (growth {:+.1} MB, peak {:.1} MB)",
        s.frames,
        s.seconds,
        1e3 * s.seconds / s.frames as f64,
        mb(base),
        mb(end),
        s.growth_mb,
        s.peak_mb
    );
    s
}

/// Issue 11's bound: less than 20 MB of growth after the warm-up.
fn assert_flat(s: &Soak) {
    assert!(
        s.growth_mb < 20.0,
        "resident memory grew by {:.1} MB over {} frames",
        s.growth_mb,
        s.frames
    );
}

#[test]
fn the_explorer_soaked_with_random_moves_keeps_its_memory_and_raises_no_gpu_error() {
    assert_flat(&soak(
        std::env::var("SOAK_FRAMES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(1000),
    ));
}

#[test]
#[ignore = "the full 10 000 frames take about a minute on llvmpipe; \
            run with --ignored (CI's default run has the 1 000-frame one)"]
fn the_explorer_soaked_for_ten_thousand_frames() {
    assert_flat(&soak(10_000));
}

/// Issue 11, item 5: "the window never blocks on a solve". A frame that has to solve the capped
/// backbone with a mean torque (multi-harmonic balance, the default there, seconds for the
/// paper's data) hands it to the worker: the frame stays short and the curves arrive later.
#[test]
fn a_frame_that_needs_multi_harmonic_balance_does_not_block() {
    let gpu = Gpu::new().expect("a GPU adapter (llvmpipe in CI)");
    let mut w = Window::new(&gpu, AppState::default(), 320, 200, Rendering::AsWindow).unwrap();
    // as the real window solves, not as offscreen pictures do (every solve in the frame)
    w.explorer.synchronous = false;
    w.frame(&gpu).unwrap();
    w.explorer.state.params.backbone = Backbone::Capped;
    w.explorer.state.params.mm = 30.0;
    let t = Instant::now();
    w.frame(&gpu).unwrap();
    let dt = t.elapsed();
    assert!(dt.as_secs_f64() < 0.5, "one frame took {dt:?}");
    assert!(w.explorer.solving(), "the solve did not go to the worker");
    let start = Instant::now();
    while w.explorer.solving() {
        assert!(start.elapsed().as_secs() < 60, "the worker never finished");
        std::thread::sleep(std::time::Duration::from_millis(20));
        w.frame(&gpu).unwrap();
    }
    let c = &w.explorer.curves()[0];
    assert_eq!(
        c.solver,
        damper_explorer::model::grid::Solver::MultiHarmonic
    );
    assert!(c.points.iter().any(|p| !p.solutions.is_empty()));
}
