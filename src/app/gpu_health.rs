//! What goes wrong on the GPU inside egui's paint callbacks, which cannot return an error: the
//! error scopes every upload runs in, the record of what they caught for the explorer to show,
//! and the fault a test injects to check that a scope catches it (only in a build with the
//! feature `fault-injection`; elsewhere `inject_fault` does nothing).

use std::sync::{Arc, Mutex};

/// GPU errors met inside paint callbacks, for the explorer to show; one per context.
#[derive(Default)]
pub struct GpuHealth {
    /// The latest error of a view's upload, until shown.
    view: Mutex<Option<String>>,
    /// The error that stopped our drawing of egui's triangles, for good (egui-wgpu draws them
    /// from then on).
    #[cfg(feature = "own-ui-meshes")]
    meshes: Mutex<Option<String>>,
}

impl GpuHealth {
    /// The context's record (made on first use).
    pub fn of(ctx: &egui::Context) -> Arc<GpuHealth> {
        ctx.data_mut(|d| {
            d.get_temp_mut_or_default::<Arc<GpuHealth>>(egui::Id::unique("gpu-health"))
                .clone()
        })
    }

    fn set(slot: &Mutex<Option<String>>, error: String) {
        if let Ok(mut s) = slot.lock() {
            s.get_or_insert(error);
        }
    }

    pub fn view_failed(&self, error: String) {
        Self::set(&self.view, error);
    }

    /// The view error not shown yet, once.
    pub fn take_view_error(&self) -> Option<String> {
        self.view.lock().ok().and_then(|mut s| s.take())
    }

    #[cfg(feature = "own-ui-meshes")]
    pub fn meshes_failed(&self, error: String) {
        Self::set(&self.meshes, error);
    }

    /// Why our drawing of egui's triangles stopped, if it did.
    #[cfg(feature = "own-ui-meshes")]
    pub fn meshes_error(&self) -> Option<String> {
        self.meshes.lock().ok().and_then(|s| s.clone())
    }
}

/// The uploads a test can make fail (feature `fault-injection`; `tests/gpu_faults.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// A view's upload in its paint callback (the plots, the Design view's map).
    View,
    /// A batch of our pipeline's UI meshes.
    Mesh,
}

#[cfg(feature = "fault-injection")]
static ARMED: [std::sync::atomic::AtomicBool; 2] = [
    std::sync::atomic::AtomicBool::new(false),
    std::sync::atomic::AtomicBool::new(false),
];

/// The next upload of `kind` also makes an invalid buffer, which its scope must catch.
#[cfg(feature = "fault-injection")]
pub fn arm(kind: Fault) {
    ARMED[kind as usize].store(true, std::sync::atomic::Ordering::Relaxed);
}

/// Whether a fault armed for `kind` still waits for its upload.
#[cfg(feature = "fault-injection")]
pub fn armed(kind: Fault) -> bool {
    ARMED[kind as usize].load(std::sync::atomic::Ordering::Relaxed)
}

/// Where a test armed `kind`, disarms it and makes an invalid buffer (mapped for reading and
/// used as vertices): a GPU error for the scope around the caller to catch. Nothing without
/// the feature `fault-injection`.
pub fn inject_fault(device: &wgpu::Device, kind: Fault) {
    #[cfg(feature = "fault-injection")]
    if ARMED[kind as usize].swap(false, std::sync::atomic::Ordering::Relaxed) {
        drop(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("injected fault"),
            size: 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::VERTEX,
            mapped_at_creation: false,
        }));
    }
    #[cfg(not(feature = "fault-injection"))]
    let _ = (device, kind);
}

/// Runs `f` (allocations, uploads) inside out-of-memory and validation error scopes; its result
/// and the first error it raised, in words.
pub fn scoped<R>(device: &wgpu::Device, f: impl FnOnce() -> R) -> (R, Option<String>) {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let r = f();
    let v = pollster::block_on(validation.pop());
    let o = pollster::block_on(oom.pop());
    (r, o.or(v).map(|e| e.to_string()))
}
