//! The speed-against-accuracy chart: error against cost, one series per method, its Pareto
//! front drawn as a line; as SVG or PNG. The cost is GPU milliseconds per frame where the
//! points were timed on a GPU, else evaluations per pixel.
//!
//! Text is laid out and drawn with a font the tool carries (DejaVu Sans Mono, its licence in
//! `assets/`), so that a machine without fonts draws the same chart.

use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

use sdf_runtime::accuracy::{BenchPoint, chart_error};

const SIZE: (u32, u32) = (900, 560);
const FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");

fn register_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| "the chart's built-in font does not load".to_string())
        })
        .clone()
}

/// The chart as SVG text.
pub fn svg(points: &[BenchPoint], title: &str) -> Result<String, String> {
    register_font()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        draw(root, points, title).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// The chart as PNG bytes.
pub fn png(points: &[BenchPoint], title: &str) -> Result<Vec<u8>, String> {
    register_font()?;
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
        draw(root, points, title).map_err(|e| e.to_string())?;
    }
    let image =
        image::RgbImage::from_raw(SIZE.0, SIZE.1, rgb).ok_or("a chart buffer of the wrong size")?;
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    points: &[BenchPoint],
    title: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let timed = points.iter().all(|p| p.gpu_ms.is_some());
    let x_max = points.iter().map(BenchPoint::cost).fold(0.0, f64::max) * 1.1;
    let x_max = if x_max > 0.0 { x_max } else { 1.0 };
    let y_min = points.iter().map(chart_error).fold(1.0, f64::min).max(1e-9) / 2.0;
    let y_max = points.iter().map(chart_error).fold(y_min, f64::max) * 2.0;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..x_max, (y_min..y_max).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(if timed {
            "GPU ms per frame (the scenes' medians, summed)"
        } else {
            "SDF evaluations per pixel (mean)"
        })
        .y_desc("error: share of pixels misclassified + depth error p95 (relative)")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .x_label_formatter(&|v| {
            if x_max < 10.0 {
                format!("{v:.2}")
            } else {
                format!("{v:.0}")
            }
        })
        .draw()?;
    let colors = [
        RGBColor(200, 60, 40),
        RGBColor(40, 110, 200),
        RGBColor(40, 160, 80),
    ];
    let mut methods: Vec<&str> = points.iter().map(|p| p.method).collect();
    methods.dedup();
    for (i, method) in methods.iter().enumerate() {
        let color = colors[i % colors.len()];
        let mine: Vec<&BenchPoint> = points.iter().filter(|p| p.method == *method).collect();
        chart
            .draw_series(
                mine.iter()
                    .map(|p| Circle::new((p.cost(), chart_error(p)), 4, color.filled())),
            )?
            .label(*method)
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, color.filled()));
        let mut front: Vec<(f64, f64)> = mine
            .iter()
            .filter(|p| p.pareto)
            .map(|p| (p.cost(), chart_error(p)))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart.draw_series(LineSeries::new(front, color.stroke_width(2)))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
