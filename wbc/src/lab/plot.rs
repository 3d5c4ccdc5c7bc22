//! The polar recovery map of a sweep (PNG, plotters): survived impulse per direction beside the
//! capture-point bound.

use super::sweep::{DirectionResult, SweepResult};
use super::LabError;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The polar recovery map: survived impulse per direction (blue) beside the capture-point bound
/// (red), both as closed curves in the (x, y) impulse plane.
pub fn recovery_map(result: &SweepResult, path: &Path) -> Result<(), LabError> {
    draw(result, path).map_err(|e| LabError::Plot(format!("{}: {e}", path.display())))
}

fn draw(result: &SweepResult, path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let root = BitMapBackend::new(path, (800, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let r = result
        .directions
        .iter()
        .map(|d| d.survived_ns.max(d.bound_ns))
        .fold(1.0, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: survived impulse vs capture-point bound ({} s pushes)",
                result.robot, result.push_duration_s
            ),
            ("sans-serif", 20),
        )
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-r..r, -r..r)?;
    chart
        .configure_mesh()
        .x_desc("impulse x (N·s)")
        .y_desc("impulse y (N·s)")
        .draw()?;
    let curve = |f: &dyn Fn(&DirectionResult) -> f64| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = result
            .directions
            .iter()
            .map(|d| {
                let a = d.angle_deg.to_radians();
                (f(d) * a.cos(), f(d) * a.sin())
            })
            .collect();
        if let Some(first) = pts.first().copied() {
            pts.push(first);
        }
        pts
    };
    chart
        .draw_series(LineSeries::new(curve(&|d| d.bound_ns), RED.stroke_width(2)))?
        .label("capture-point bound (LIP, no stepping)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    chart
        .draw_series(LineSeries::new(
            curve(&|d| d.survived_ns),
            BLUE.stroke_width(3),
        ))?
        .label("survived (wbc, bisection)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    chart.draw_series(
        curve(&|d| d.survived_ns)
            .into_iter()
            .map(|p| Circle::new(p, 4, BLUE.filled())),
    )?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
