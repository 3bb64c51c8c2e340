//! Running the binary, as the command-line tests do.

use std::path::PathBuf;
use std::process::{Command, Output};

pub const BIN: &str = env!("CARGO_BIN_EXE_damper-explorer");

pub fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// An empty scratch folder of this test binary's own.
pub fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("damper-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The command's picture, `--format png` at `size` into `out`, read back.
pub fn png_of(
    args: &[&str],
    out: &std::path::Path,
    size: (u32, u32),
) -> damper_explorer::render::RgbaImage {
    let (w, h) = (size.0.to_string(), size.1.to_string());
    let mut png = args.to_vec();
    png.extend(["--format", "png", "--width", &w, "--height", &h]);
    png.extend(["--out", out.to_str().unwrap()]);
    let o = run(&png);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = damper_explorer::render::read_png(out).unwrap();
    assert_eq!((img.width, img.height), size);
    img
}
