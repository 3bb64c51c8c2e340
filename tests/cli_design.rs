//! The design commands as scripts use them: `objectives`, `map` (JSON shape, shards and
//! `merge`, bit for bit), `optimize`, and bad input refused with exit 2 before any work.

mod common;

use common::cli::{dir, run, stderr};
use serde_json::Value;
use std::path::PathBuf;

const MAP: [&str; 7] = [
    "map",
    "--x",
    "p=1e4:1e6:7",
    "--y",
    "c=0.1:10:5",
    "--log-x",
    "--log-y",
];

/// A map's values, row by row (every cell answered).
fn cells(v: &Value) -> Vec<f64> {
    v["values"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()))
        .collect()
}

#[test]
fn objectives_lists_every_name_with_unit_and_direction() {
    let o = run(&["objectives", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = v["objectives"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["name"].as_str().unwrap())
        .collect();
    for n in [
        "peak-a1",
        "peak-a2",
        "peak-torque-ratio",
        "peak-heat-discs",
        "peak-heat-oil",
        "work-discs",
        "gamma-peak-a1",
        "solutions",
    ] {
        assert!(names.contains(&n), "{n}");
    }
    for o in v["objectives"].as_array().unwrap() {
        assert!(["minimise", "maximise"].contains(&o["direction"].as_str().unwrap()));
        assert!(!o["unit"].as_str().unwrap().is_empty());
        assert!(o["meaning"].as_str().unwrap().len() > 20);
    }
    let text = run(&["objectives"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("work-discs"));
}

#[test]
fn map_json_has_the_documented_shape() {
    let mut args = MAP.to_vec();
    args.extend(["--objective", "peak-a1"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["x"]["key"], "p");
    assert_eq!(v["y"]["key"], "c");
    let xs = v["x"]["values"].as_array().unwrap();
    assert_eq!(xs.len(), 7);
    assert_eq!((xs[0].as_f64(), xs[6].as_f64()), (Some(1e4), Some(1e6)));
    assert_eq!(v["objective"]["name"], "peak-a1");
    assert_eq!(v["objective"]["direction"], "minimise");
    assert_eq!(v["band"]["min"], 0.05);
    assert_eq!(v["band"]["max"], 5.0);
    // the default solver, named
    assert_eq!(v["solver"], "mhb");
    let values = v["values"].as_array().unwrap();
    assert_eq!(values.len(), 5);
    assert!(values.iter().all(|row| row.as_array().unwrap().len() == 7));
    assert_eq!(v["flags"].as_array().unwrap().len(), 5);
    // values[j][i] is the cell at x[i], y[j]: a1 falls as p grows (along a row)
    let row = values[2].as_array().unwrap();
    assert!(row[0].as_f64().unwrap() > row[6].as_f64().unwrap());
    let best = &v["best"];
    let min = values
        .iter()
        .flat_map(|r| r.as_array().unwrap())
        .map(|c| c.as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best["value"].as_f64(), Some(min));
    assert_eq!(best["x"].as_f64(), Some(1e6));
    assert!(v["flag_bits"]["gross-slip"].is_u64());
}

#[test]
fn shards_merge_into_the_unsharded_map_bit_for_bit() {
    let d = dir("design-shards");
    let whole = d.join("whole.json");
    let mut args = MAP.to_vec();
    let out = whole.to_str().unwrap();
    args.extend([
        "--objective",
        "peak-heat-oil",
        "--solver",
        "closed-form",
        "--out",
        out,
    ]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let parts: Vec<PathBuf> = (1..=3).map(|k| d.join(format!("part{k}.json"))).collect();
    for (k, p) in parts.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let mut a = MAP.to_vec();
        a.extend([
            "--objective",
            "peak-heat-oil",
            "--solver",
            "closed-form",
            "--shard",
            &shard,
            "--out",
            p.to_str().unwrap(),
        ]);
        let o = run(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
        // cells alone go round the shards along a row and a column (i + j·(7 mod 3) modulo
        // 3): 11 or 12 each
        let cells = v["cells"].as_array().unwrap();
        assert!(cells.iter().all(|c| {
            let index = c[0].as_u64().unwrap();
            (index % 7 + index / 7) % 3 == k as u64
        }));
        assert!((11..=12).contains(&cells.len()));
        assert_eq!(v["version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(v["command"][0], "map");
    }
    let p: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    let merged = d.join("merged.json");
    let o = run(&["merge", p[2], p[0], p[1], "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap()
    );
    // CSV straight from the merge
    let o = run(&["merge", p[0], p[1], p[2], "--format", "csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 36);

    // refused: a missing shard, a duplicate, another map's shard, a whole map
    let o = run(&["merge", p[0], p[1]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("shard 3 of 3 is missing"),
        "{}",
        stderr(&o)
    );
    let o = run(&["merge", p[0], p[1], p[1], p[2]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("both shard 2/3"), "{}", stderr(&o));
    let other = d.join("other.json");
    let o = run(&[
        "map",
        "--x",
        "p=1e4:1e6:7",
        "--y",
        "c=0.1:20:5",
        "--log-x",
        "--log-y",
        "--objective",
        "peak-heat-oil",
        "--solver",
        "closed-form",
        "--shard",
        "3/3",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["merge", p[0], p[1], other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("different maps"), "{}", stderr(&o));
    let o = run(&["merge", whole.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).lines().count(), 1);
}

#[test]
fn optimize_json_has_the_documented_shape() {
    let o = run(&[
        "optimize",
        "--over",
        "p=1e4:1e6",
        "--objective",
        "work-discs",
        "--at",
        "0.3",
        "--backbone",
        "capped",
        "--solver",
        "hb",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["key"], "p");
    assert_eq!(v["objective"]["direction"], "maximise");
    let best = v["best"].as_array().unwrap();
    let p = best[0]["value"].as_f64().unwrap();
    let w = best[0]["objective"].as_f64().unwrap();
    assert!(best[0]["at_bound"].is_null());
    let scan = v["scan"].as_array().unwrap();
    assert_eq!(scan.len(), 41);
    assert_eq!(scan[0][0].as_f64(), Some(1e4));
    // the optimum beats every scan point, and lies between scan points
    for s in scan {
        assert!(s[1].as_f64().unwrap() <= w);
    }
    assert!(p > 1e4 && p < 1e6);
}

#[test]
fn bad_input_exits_2_with_one_line_before_any_work() {
    let d = dir("design-bad");
    let out = d.join("map.json");
    let out = out.to_str().unwrap();
    let cases: Vec<Vec<&str>> = vec![
        // μ and p enter only as a product
        vec![
            "map",
            "--x",
            "mu=0.1:0.5:4",
            "--y",
            "p=1e4:1e5:4",
            "--objective",
            "peak-a1",
            "--out",
            out,
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "nope",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:600",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "p=1:2:4",
            "--objective",
            "peak-a1",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
            "--at",
            "0.3",
            "--band",
            "0.1:1",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "gamma-peak-a1",
            "--at",
            "0.3",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
            "--shard",
            "0/4",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
            "--shard",
            "1/4",
            "--format",
            "csv",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
            "--format",
            "png",
        ],
        vec![
            "map",
            "--x",
            "c=-1:2:4",
            "--y",
            "p=1e4:1e6:4",
            "--objective",
            "peak-a1",
            "--log-x",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
            "--backbone",
            "capped",
            "--solver",
            "closed-form",
        ],
        vec![
            "map",
            "--x",
            "p=1e4:1e6:4",
            "--y",
            "c=1:2:4",
            "--objective",
            "peak-a1",
            "--out",
            "/nonexistent-folder/map.json",
        ],
        vec!["optimize", "--over", "p=1e6:1e4", "--objective", "peak-a1"],
        vec!["optimize", "--over", "p", "--objective", "peak-a1"],
        vec![
            "optimize",
            "--over",
            "p=1e4:1e6",
            "--objective",
            "peak-a1",
            "--scale",
            "cubic",
        ],
        vec![
            "optimize",
            "--over",
            "p=1e4:1e6",
            "--objective",
            "peak-a1",
            "--band",
            "3:1",
        ],
    ];
    for args in &cases {
        let t = std::time::Instant::now();
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).lines().count(), 1, "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
        assert!(t.elapsed().as_secs_f64() < 5.0, "{args:?} did work first");
    }
    // nothing was written, not even a temporary file
    assert!(std::fs::read_dir(&d).unwrap().next().is_none());
    let o = run(&cases[0]);
    assert!(stderr(&o).contains("product"), "{}", stderr(&o));
}

/// Where the best cell is also the best unflagged one, the PNG marks it in blue, as the
/// explorer does (the ink ring of the best cell used to hide it).
#[test]
fn map_png_marks_an_unflagged_best_cell_in_blue_as_the_explorer_does() {
    let d = dir("design-png-best");
    let out = d.join("map.png");
    let mut args = MAP.to_vec();
    args.extend([
        "--objective",
        "peak-a1",
        "--solver",
        "hb",
        "--backbone",
        "capped",
    ]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        v["best"], v["best_clean"],
        "the case has an unflagged best cell"
    );
    let (i, j) = (
        v["best"]["i"].as_f64().unwrap(),
        v["best"]["j"].as_f64().unwrap(),
    );
    let (nx, ny) = (v["x"]["n"].as_f64().unwrap(), v["y"]["n"].as_f64().unwrap());
    args.extend(["--format", "png", "--width", "480", "--height", "360"]);
    args.extend(["--out", out.to_str().unwrap()]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = damper_explorer::render::read_png(&out).unwrap();
    // the map's area in a 480 × 360 picture: 88 px from the left, 132 from the right, 64 from
    // the top, 58 from the bottom
    let x = 88.0 + i / (nx - 1.0) * (480.0 - 220.0);
    let y = 64.0 + (1.0 - j / (ny - 1.0)) * (360.0 - 122.0);
    let [r, g, b, _] = img.pixel(x.round() as u32, y.round() as u32).unwrap();
    assert!(
        r < 90 && g > 150 && b > 200,
        "at ({x}, {y}): {:?}",
        [r, g, b]
    );
}

#[test]
fn map_png_is_drawn_at_the_size_asked() {
    let d = dir("design-png");
    let out = d.join("map.png");
    let mut args = MAP.to_vec();
    args.extend([
        "--objective",
        "peak-a1",
        "--solver",
        "closed-form",
        "--format",
        "png",
        "--width",
        "480",
        "--height",
        "360",
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = damper_explorer::render::read_png(&out).unwrap();
    assert_eq!((img.width, img.height), (480, 360));
    // white paper outside the map; the colour map inside (a1 falls with p: yellow left, dark
    // violet right)
    assert_eq!(img.pixel(2, 2), Some([255, 255, 255, 255]));
    let left = img.pixel(95, 180).unwrap();
    let right = img.pixel(340, 180).unwrap();
    assert!(left[1] > 150 && left[2] < 150, "{left:?}");
    assert!(right[1] < 80 && right[2] > 60, "{right:?}");
    // the merge draws the same picture from shards
    let parts: Vec<PathBuf> = (1..=2).map(|k| d.join(format!("p{k}.json"))).collect();
    for (k, p) in parts.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        let mut a = MAP.to_vec();
        a.extend([
            "--objective",
            "peak-a1",
            "--solver",
            "closed-form",
            "--shard",
            &shard,
            "--out",
            p.to_str().unwrap(),
        ]);
        assert!(run(&a).status.success());
    }
    let merged = d.join("merged.png");
    let o = run(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        "--format",
        "png",
        "--width",
        "480",
        "--height",
        "360",
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(damper_explorer::render::read_png(&merged).unwrap(), img);
}

#[test]
fn map_on_the_gpu_agrees_with_the_cpu() {
    let mut args = MAP.to_vec();
    args.extend(["--objective", "work-discs"]);
    let mut closed = args.clone();
    closed.extend(["--solver", "closed-form"]);
    let cpu: Value = serde_json::from_slice(&run(&closed).stdout).unwrap();
    // --gpu alone chooses the closed form, the GPU's solver
    args.push("--gpu");
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let gpu: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(gpu["solver"], "closed-form");
    assert_eq!(cpu["flags"], gpu["flags"]);
    for (c, g) in cells(&cpu).iter().zip(cells(&gpu)) {
        assert!((c - g).abs() <= 1e-9 * c.abs(), "{c} vs {g}");
    }
    // what the GPU path does not cover is refused before any work
    let mut args = MAP.to_vec();
    args.extend(["--objective", "peak-heat-oil", "--gpu"]);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--gpu"), "{}", stderr(&o));
}

#[test]
fn multi_harmonic_answers_carry_their_error_estimate_through_shards_and_merge() {
    let d = dir("design-estimate");
    let map = [
        "map",
        "--x",
        "p=5e4:2e5:3",
        "--y",
        "c=0.5:2:2",
        "--log-x",
        "--objective",
        "peak-a1",
        "--band",
        "0.5:3",
        "--solver",
        "mhb",
    ];
    let o = run(&map);
    assert!(o.status.success(), "{}", stderr(&o));
    let whole: Value = serde_json::from_slice(&o.stdout).unwrap();
    let grid = whole["error_estimate"].as_array().unwrap();
    for row in grid {
        for e in row.as_array().unwrap() {
            let e = e.as_f64().unwrap();
            assert!(e > 0.0 && e < 0.05, "{e}");
        }
    }
    assert!(whole["best"]["error_estimate"].as_f64().is_some());
    // the parts keep each cell's estimate, and the merge puts them back in the grid
    let mut parts = Vec::new();
    for k in 1..=2 {
        let out = d.join(format!("part-{k}.json"));
        let shard = format!("{k}/2");
        let mut args = map.to_vec();
        args.extend(["--shard", &shard, "--out", out.to_str().unwrap()]);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let part: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert!(
            part["cells"]
                .as_array()
                .unwrap()
                .iter()
                .all(|c| c[4].as_f64().is_some())
        );
        parts.push(out.to_str().unwrap().to_string());
    }
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let merged: Value = serde_json::from_slice(&o.stdout).unwrap();
    // each tile's cells followed from the same neighbours as in the whole map: bit for bit
    assert_eq!(merged, whole);
    let parts_grid = merged["error_estimate"].as_array().unwrap();
    assert_eq!(parts_grid.len(), grid.len());
    assert!(
        parts_grid
            .iter()
            .flat_map(|r| r.as_array().unwrap())
            .all(|e| e.as_f64().is_some())
    );
    // an optimum says it too, by either solver
    let best_estimate = |solver: &str| {
        let o = run(&[
            "optimize",
            "--over",
            "p=5e4:2e5",
            "--objective",
            "peak-a1",
            "--band",
            "0.5:3",
            "--solver",
            solver,
            "--scan",
            "5",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        v["best"][0]["error_estimate"].as_f64()
    };
    assert!(best_estimate("mhb").is_some_and(|e| e > 0.0));
    assert!(best_estimate("hb").is_some_and(|e| e > 0.0));
}
