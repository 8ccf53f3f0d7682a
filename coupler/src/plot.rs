// SPDX-License-Identifier: GPL-3.0-or-later
//! Plots people would rather look at than read (SVG, via plotters).

use plotters::prelude::*;
use std::path::Path;

/// One time of a packed bed's pressure drop and its references (NaN: no such reference).
pub struct DpSample {
    pub u: f64,
    pub dp: f64,
    pub ergun: f64,
    pub law: f64,
    pub native: f64,
}

/// Pressure drop against superficial velocity: the run, Ergun, the drag law's published form,
/// native CFDEM's run (when given), the bed weight per area and U_mf.
pub fn pressure_drop(path: &Path, samples: &[DpSample], weight: f64, u_mf: f64, law: &str) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let u_max = samples.iter().map(|s| s.u).fold(0.0, f64::max).max(1e-12);
    let dp_max = samples.iter().map(|s| s.dp.max(s.ergun.min(2.0 * weight)).max(s.law.min(2.0 * weight))).fold(weight, f64::max) * 1.1;
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("packed bed: pressure drop vs superficial velocity ({law})"), ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..u_max * 1.02, 0.0..dp_max)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc("U superficial [m/s]").y_desc("dp [Pa]").draw().map_err(|e| err(&e))?;
    chart
        .draw_series(samples.iter().map(|s| Circle::new((s.u, s.dp), 2, BLUE.filled())))
        .map_err(|e| err(&e))?
        .label("tandem run")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLUE.filled()));
    chart
        .draw_series(LineSeries::new(samples.iter().map(|s| (s.u, s.ergun)).filter(|p| p.1 <= dp_max), RED.stroke_width(2)))
        .map_err(|e| err(&e))?
        .label("Ergun (measured bed: wall annulus + core, porosity profile)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(samples.iter().map(|s| (s.u, s.law)).filter(|p| p.1 <= dp_max), GREEN.stroke_width(2)))
        .map_err(|e| err(&e))?
        .label(format!("{law}, published form (same measured bed)"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREEN.stroke_width(2)));
    if samples.iter().any(|s| s.native.is_finite()) {
        chart
            .draw_series(samples.iter().filter(|s| s.native.is_finite()).map(|s| Cross::new((s.u, s.native), 2, MAGENTA)))
            .map_err(|e| err(&e))?
            .label("native CFDEM (same case)")
            .legend(|(x, y)| Cross::new((x + 10, y), 3, MAGENTA));
    }
    chart
        .draw_series(LineSeries::new(vec![(0.0, weight), (u_max * 1.02, weight)], BLACK.stroke_width(1)))
        .map_err(|e| err(&e))?
        .label("buoyant bed weight / area")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    chart.draw_series(LineSeries::new(vec![(u_mf, 0.0), (u_mf, dp_max)], BLACK.mix(0.4))).map_err(|e| err(&e))?;
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).position(SeriesLabelPosition::UpperLeft).draw().map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Figure of merit (largest relative error of the check) against wall time, one point per variant.
pub fn trade_off(path: &Path, rows: &[crate::study::StudyRow]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let ok: Vec<&crate::study::StudyRow> = rows.iter().filter(|r| r.wall.is_finite() && r.merit.is_finite()).collect();
    let w_max = ok.iter().map(|r| r.wall).fold(0.0, f64::max).max(1e-9) * 1.45;
    let m_max = ok.iter().map(|r| 100.0 * r.merit).fold(0.0, f64::max).max(1e-9) * 1.15;
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption("accuracy vs time", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..w_max, 0.0..m_max)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc("wall time [s]").y_desc("largest check error [%]").draw().map_err(|e| err(&e))?;
    chart
        .draw_series(ok.iter().map(|r| {
            let color = if r.passed { BLUE } else { RED };
            EmptyElement::at((r.wall, 100.0 * r.merit)) + Circle::new((0, 0), 4, color.filled()) + Text::new(r.label.clone(), (6, -12), ("sans-serif", 13))
        }))
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// One group of points on a parity plot.
pub struct ParitySeries {
    pub label: String,
    /// (reference, predicted), both > 0.
    pub points: Vec<(f64, f64)>,
}

/// Predicted against reference on log-log axes with the line y = x and a +-10 % band.
pub fn parity(path: &Path, title: &str, x_desc: &str, y_desc: &str, series: &[ParitySeries]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let all = series.iter().flat_map(|s| s.points.iter().flat_map(|p| [p.0, p.1])).filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = all.fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
    if !(lo.is_finite() && hi > lo) {
        return Err(err(&"no positive points to plot"));
    }
    let (lo, hi) = (lo / 1.3, hi * 1.3);
    let root = SVGBackend::new(path, (900, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((lo..hi).log_scale(), (lo..hi).log_scale())
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).draw().map_err(|e| err(&e))?;
    chart.draw_series(LineSeries::new(vec![(lo, lo), (hi, hi)], BLACK)).map_err(|e| err(&e))?;
    for f in [0.9, 1.1] {
        chart.draw_series(LineSeries::new(vec![(lo, lo * f), (hi, hi * f)], BLACK.mix(0.3))).map_err(|e| err(&e))?;
    }
    let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (k, s) in series.iter().enumerate() {
        let c = colours[k % colours.len()];
        chart
            .draw_series(s.points.iter().filter(|p| p.0 > 0.0 && p.1 > 0.0).map(move |p| Circle::new(*p, 3, c.filled())))
            .map_err(|e| err(&e))?
            .label(s.label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).position(SeriesLabelPosition::UpperLeft).draw().map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
