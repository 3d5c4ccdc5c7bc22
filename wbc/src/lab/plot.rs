//! The polar recovery map of a sweep (PNG, plotters): the largest recovered impulse per direction
//! beside the 0-step bounds of the LIP (finite-push, the yardstick, and impulsive) and, for a robot
//! with step limits, the 1-step capture bound.

use super::sweep::{DirectionResult, SweepResult};
use super::LabError;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The polar recovery map: recovered impulse per direction (blue) beside the finite-push bound
/// (red), the torque-limited bound (magenta), the impulsive bound (thin orange) and the 1-step
/// bound where there is one (green), closed curves in the (x, y) impulse plane; with `compare`,
/// that sweep's recovered curve too (cyan, labelled by its strategy).
pub fn recovery_map(
    result: &SweepResult,
    compare: Option<&SweepResult>,
    path: &Path,
) -> Result<(), LabError> {
    draw(result, compare, path).map_err(|e| LabError::Plot(format!("{}: {e}", path.display())))
}

fn draw(
    result: &SweepResult,
    compare: Option<&SweepResult>,
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    const ORANGE: RGBColor = RGBColor(230, 140, 0);
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let root = BitMapBackend::new(path, (800, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let r = result
        .directions
        .iter()
        .map(|d| {
            d.survived_ns
                .max(d.bound_ns)
                .max(d.bound_impulsive_ns)
                .max(d.bound_one_step_ns.unwrap_or(0.0))
        })
        .fold(1.0, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: recovered impulse vs capture bounds ({} s pushes{})",
                result.robot,
                result.push_duration_s,
                if result.plant_mismatch {
                    ", plant ≠ model"
                } else {
                    ""
                }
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
    let curve_of = |result: &SweepResult, f: &dyn Fn(&DirectionResult) -> f64| -> Vec<(f64, f64)> {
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
    let curve = |f: &dyn Fn(&DirectionResult) -> f64| curve_of(result, f);
    chart
        .draw_series(LineSeries::new(curve(&|d| d.bound_ns), RED.stroke_width(2)))?
        .label("finite-push 0-step bound (LIP, CoP at the edge during the push)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    let torque_limited = curve(&|d| d.bound_torque_limited_ns);
    chart
        .draw_series(LineSeries::new(torque_limited, MAGENTA.stroke_width(2)))?
        .label("torque-limited finite-push bound (the CoPs the legs can carry)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], MAGENTA));
    let impulsive = curve(&|d| d.bound_impulsive_ns);
    chart
        .draw_series(LineSeries::new(impulsive, ORANGE.stroke_width(1)))?
        .label("impulsive 0-step bound (m ω d)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ORANGE));
    if result
        .directions
        .iter()
        .all(|d| d.bound_one_step_ns.is_some())
    {
        let one_step = curve(&|d| d.bound_one_step_ns.unwrap_or(0.0));
        chart
            .draw_series(LineSeries::new(one_step, GREEN.stroke_width(2)))?
            .label("1-step capture bound (LIP, step limits, finite push)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREEN));
    }
    if result
        .directions
        .iter()
        .all(|d| d.bound_one_step_planar_ns.is_some())
    {
        const DARK_GREEN: RGBColor = RGBColor(0, 110, 40);
        let planar = curve(&|d| d.bound_one_step_planar_ns.unwrap_or(0.0));
        chart
            .draw_series(DashedLineSeries::new(
                planar,
                6,
                4,
                DARK_GREEN.stroke_width(2),
            ))?
            .label("planar 1-step bound (the capture point followed in the plane)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], DARK_GREEN));
    }
    if let Some(other) = compare {
        const CYAN: RGBColor = RGBColor(0, 170, 200);
        chart
            .draw_series(LineSeries::new(
                curve_of(other, &|d| d.survived_ns),
                CYAN.stroke_width(2),
            ))?
            .label(format!("recovered, {}", other.curve_name()))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], CYAN));
    }
    chart
        .draw_series(LineSeries::new(
            curve(&|d| d.survived_ns),
            BLUE.stroke_width(3),
        ))?
        .label(format!(
            "recovered, {} (wbc, bisection)",
            result.curve_name()
        ))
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
