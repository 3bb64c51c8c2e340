//! The map view offscreen (llvmpipe in CI): colours follow the colour map across the field and
//! the colour bar, contour lines sit at their levels, marked and empty cells are hatched, the
//! frame, tick marks and markers land where they should, and an sRGB target gives the same
//! picture.

use damper_explorer::render::{
    Axis, Frame, Gpu, MapField, MapFrame, MapPlot, OffscreenRenderer, PixelRect, PlotArea,
    PlotTransform, Rgba, RgbaImage, Series, View, ViewContent, colormap,
};
use std::sync::OnceLock;

const W: u32 = 200;
const H: u32 = 120;
const BG: Rgba = Rgba::new(1.0, 1.0, 1.0, 1.0);

fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new().map_err(|e| e.to_string())) {
        Ok(g) => g,
        Err(e) => panic!("no usable GPU adapter for the map tests ({e}); CI provides llvmpipe"),
    }
}

fn area() -> PlotArea {
    PlotArea::new(20.0, 10.0, 140.0, 90.0)
}

fn bar() -> PlotArea {
    PlotArea::new(172.0, 10.0, 12.0, 90.0)
}

/// A field whose value is its x index: the colour fraction runs 0 → 1 left to right.
fn ramp(nx: usize, ny: usize) -> MapPlot {
    let tr = PlotTransform::new(Axis::linear(0.0, 1.0), Axis::linear(0.0, 1.0), area());
    let values = (0..nx * ny).map(|k| (k % nx) as f64).collect();
    let mut m = MapPlot::new(
        tr,
        MapField {
            nx,
            ny,
            values,
            marked: Vec::new(),
            shaded: Vec::new(),
        },
    );
    m.scale = Axis::linear(0.0, (nx - 1) as f64);
    m.frame = None;
    m
}

fn render_as(m: MapPlot, format: wgpu::TextureFormat) -> RgbaImage {
    let g = gpu();
    let frame = Frame {
        background: BG,
        views: vec![View {
            rect: PixelRect::new(0, 0, W, H),
            content: ViewContent::Map(m),
        }],
    };
    let mut r = OffscreenRenderer::new(g, format).unwrap();
    r.render(g, &frame, W, H).unwrap()
}

fn render(m: MapPlot) -> RgbaImage {
    render_as(m, wgpu::TextureFormat::Rgba8Unorm)
}

fn u8s(c: Rgba) -> [u8; 4] {
    c.0.map(|v| (v * 255.0).round() as u8)
}

fn close(a: [u8; 4], b: [u8; 4], tol: u8) -> bool {
    a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= tol)
}

/// The colour-map fraction at the centre of pixel column `px` of the area.
fn fraction_at(px: u32) -> f64 {
    let a = area();
    ((f64::from(px) + 0.5 - a.left) / a.width).clamp(0.0, 1.0)
}

#[test]
fn colours_follow_the_map_across_the_field_and_the_bar() {
    let mut m = ramp(5, 3);
    m.colorbar = Some(bar());
    let img = render(m);
    let y = 55;
    for px in [21, 50, 90, 130, 159] {
        let want = u8s(colormap(fraction_at(px)));
        let got = img.pixel(px, y).unwrap();
        assert!(close(got, want, 2), "x = {px}: {got:?} vs {want:?}");
    }
    // outside the area and the bar: the background
    assert_eq!(img.pixel(10, 55).unwrap(), [255, 255, 255, 255]);
    assert_eq!(img.pixel(166, 55).unwrap(), [255, 255, 255, 255]);
    // the bar: low values at the bottom, high at the top
    let b = bar();
    for py in [11u32, 55, 99] {
        let t = (b.bottom() - (f64::from(py) + 0.5)) / b.height;
        let want = u8s(colormap(t));
        let got = img.pixel(178, py).unwrap();
        assert!(close(got, want, 2), "bar y = {py}: {got:?} vs {want:?}");
    }
}

#[test]
fn contours_sit_at_their_levels() {
    let mut m = ramp(5, 3);
    m.contours = 3;
    m.contour_color = Rgba::new(0.0, 0.0, 0.0, 1.0);
    let img = render(m);
    let a = area();
    let lum = |c: [u8; 4]| u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
    for level in [0.25, 0.5, 0.75] {
        let x = a.left + level * a.width;
        // the darkest pixel of the row near the level is on it
        let (dark, _) = (x as u32 - 3..=x as u32 + 3)
            .map(|px| (px, lum(img.pixel(px, 55).unwrap())))
            .min_by_key(|&(_, l)| l)
            .unwrap();
        assert!(
            (f64::from(dark) + 0.5 - x).abs() <= 1.0,
            "level {level} at {dark}"
        );
        let line = img.pixel(dark, 55).unwrap();
        // a one-pixel line between two pixel centres covers each by about half
        assert!(lum(line) * 10 < lum(u8s(colormap(level))) * 7, "{line:?}");
        // and a few pixels away the colour map is untouched
        let off = dark + 5;
        let want = u8s(colormap(fraction_at(off)));
        assert!(close(img.pixel(off, 55).unwrap(), want, 2));
    }
}

#[test]
fn marked_and_empty_cells_are_hatched_not_hidden() {
    let tr = PlotTransform::new(Axis::linear(0.0, 1.0), Axis::linear(0.0, 1.0), area());
    let n = 4;
    let mut values = vec![0.5; n * n];
    values[n * n - 1] = f64::NAN; // top right: no value
    let marked = (0..n * n).map(|k| k % n == 1).collect();
    let mut m = MapPlot::new(
        tr,
        MapField {
            nx: n,
            ny: n,
            values,
            marked,
            shaded: Vec::new(),
        },
    );
    m.scale = Axis::linear(0.0, 1.0);
    m.frame = None;
    m.hatch_color = Rgba::new(1.0, 1.0, 1.0, 1.0);
    m.missing_color = Rgba::new(1.0, 0.0, 1.0, 1.0);
    let img = render(m);
    let a = area();
    let plain = u8s(colormap(0.5));
    let column = |i: f64| (a.left + i / 3.0 * a.width) as u32;
    let rows = 40..70u32;
    // unmarked cells (nearest grid column 0 or 2): the map's colour only
    for y in rows.clone() {
        for x in [column(0.0) + 3, column(2.0)] {
            assert!(close(img.pixel(x, y).unwrap(), plain, 2), "({x}, {y})");
        }
    }
    // marked cells (grid column 1): the colour shows, and so do hatch lines
    let px: Vec<[u8; 4]> = rows
        .clone()
        .flat_map(|y| (column(1.0) - 8..column(1.0) + 8).map(move |x| (x, y)))
        .map(|(x, y)| img.pixel(x, y).unwrap())
        .collect();
    assert!(px.iter().any(|&c| close(c, plain, 2)));
    assert!(px.contains(&[255, 255, 255, 255]));
    // the cell without a value: the missing colour, hatched
    let img = &img;
    let corner: Vec<[u8; 4]> = (12..20u32)
        .flat_map(|y| (150..158u32).map(move |x| img.pixel(x, y).unwrap()))
        .collect();
    assert!(corner.contains(&[255, 0, 255, 255]));
    assert!(
        corner
            .iter()
            .all(|&c| c[1] == 0 || c == [255, 255, 255, 255])
    );
}

#[test]
fn cells_outside_the_limits_are_dimmed_to_grey_not_hidden() {
    let tr = PlotTransform::new(Axis::linear(0.0, 1.0), Axis::linear(0.0, 1.0), area());
    let n = 4;
    let shaded = (0..n * n).map(|k| k % n == 2).collect();
    let mut m = MapPlot::new(
        tr,
        MapField {
            nx: n,
            ny: n,
            values: vec![0.8; n * n],
            marked: Vec::new(),
            shaded,
        },
    );
    m.scale = Axis::linear(0.0, 1.0);
    m.frame = None;
    let img = render(m);
    let a = area();
    let lum = |c: [u8; 4]| u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
    let plain = u8s(colormap(0.8));
    let column = |i: f64| (a.left + i / 3.0 * a.width) as u32;
    for y in 40..70u32 {
        assert!(close(img.pixel(column(0.0) + 3, y).unwrap(), plain, 2));
        let dim = img.pixel(column(2.0), y).unwrap();
        // darker than the colour it stands for, and nearly grey, but not black
        assert!(lum(dim) * 10 < lum(plain) * 7 && lum(dim) > 20, "{dim:?}");
        let spread = dim[..3].iter().max().unwrap() - dim[..3].iter().min().unwrap();
        let plain_spread = plain[..3].iter().max().unwrap() - plain[..3].iter().min().unwrap();
        assert!(spread * 3 < plain_spread, "{dim:?} against {plain:?}");
    }
}

#[test]
fn frame_ticks_and_markers_land_where_they_should() {
    let tr = PlotTransform::new(Axis::log10(1.0, 100.0), Axis::linear(0.0, 4.0), area());
    let mut m = ramp(3, 3);
    m.transform = tr;
    m.colorbar = Some(bar());
    m.frame = Some(MapFrame {
        color: Rgba::BLACK,
        width: 1.0,
        tick_length: 6.0,
        target_ticks: 4,
    });
    let red = Rgba::new(1.0, 0.0, 0.0, 1.0);
    m.overlay.push(Series::markers(vec![[10.0, 2.0]], red, 4.0));
    let img = render(m.clone());
    let is_dark = |c: [u8; 4]| c[0] < 80 && c[1] < 80 && c[2] < 80;
    // the major x ticks of a log axis are decades, marked below the area
    let a = area();
    let xt: Vec<f64> = m
        .x_ticks()
        .iter()
        .filter(|t| t.0.major)
        .map(|t| t.1)
        .collect();
    assert_eq!(xt.len(), 3);
    for x in xt {
        let c = img.pixel(x as u32, a.bottom() as u32 + 3).unwrap();
        assert!(is_dark(c), "x tick at {x}: {c:?}");
    }
    for (_, y) in m.y_ticks() {
        let c = img.pixel(a.left as u32 - 4, y as u32).unwrap();
        assert!(is_dark(c), "y tick at {y}: {c:?}");
    }
    let bt = m.bar_ticks();
    assert!(bt.len() >= 3);
    for (_, y) in bt {
        let c = img.pixel(bar().right() as u32 + 3, y as u32).unwrap();
        assert!(is_dark(c), "bar tick at {y}: {c:?}");
    }
    // the frame, and nothing between the ticks below the area
    assert!(is_dark(img.pixel(90, a.bottom() as u32).unwrap()));
    assert_eq!(
        img.pixel(55, a.bottom() as u32 + 4).unwrap(),
        [255, 255, 255, 255]
    );
    // the marker at (10, 2): the middle of the area
    let c = img.pixel(90, 55).unwrap();
    assert!(c[0] > 200 && c[1] < 60 && c[2] < 60, "{c:?}");
}

#[test]
fn an_srgb_target_gives_the_same_picture() {
    let mut m = ramp(5, 3);
    m.contours = 4;
    m.colorbar = Some(bar());
    let a = render(m.clone());
    let b = render_as(m, wgpu::TextureFormat::Rgba8UnormSrgb);
    let worst = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap();
    assert!(worst <= 2, "{worst}");
}
