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

/// One variant of a study, as the trade-off plot needs it.
pub struct TradePoint {
    pub label: String,
    pub wall: f64,
    pub error_pct: f64,
    pub passed: bool,
    pub pareto: bool,
}

/// An axis range from the data: log when it spans more than a factor 20 (and is positive).
fn axis(values: impl Iterator<Item = f64> + Clone) -> (f64, f64, bool) {
    let lo = values.clone().filter(|v| *v > 0.0).fold(f64::INFINITY, f64::min);
    let hi = values.fold(0.0, f64::max).max(1e-12);
    if lo.is_finite() && hi / lo > 20.0 {
        (lo / 1.6, hi * 1.6, true)
    } else {
        (0.0, hi * 1.2, false)
    }
}

/// Figure of merit (largest relative error of the check, %) against wall time, one point per
/// variant: the Pareto front drawn as a step line, the check's tolerance as a dashed line, log
/// axes where the range calls for it, labels kept on the canvas (to the left of points in the
/// right third).
pub fn trade_off(path: &Path, points: &[TradePoint], tolerance_pct: Option<f64>) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let ok: Vec<&TradePoint> = points.iter().filter(|r| r.wall.is_finite() && r.error_pct.is_finite()).collect();
    let (x0, x1, xlog) = axis(ok.iter().map(|r| r.wall));
    let (y0, y1, ylog) = axis(ok.iter().map(|r| r.error_pct).chain(tolerance_pct));
    // a zero error has no place on a log axis: it sits at the bottom
    let y_of = |y: f64| if ylog { y.max(y0) } else { y };
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut builder = ChartBuilder::on(&root);
    builder.caption("accuracy vs time (Pareto front in blue)", ("sans-serif", 22)).margin(20).x_label_area_size(45).y_label_area_size(70);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart.map_err(|e| err(&e))?;
            chart.configure_mesh().x_desc(if xlog { "wall time [s] (log)" } else { "wall time [s]" }).y_desc(if ylog { "largest check error [%] (log)" } else { "largest check error [%]" }).draw().map_err(|e| err(&e))?;
            if let Some(t) = tolerance_pct {
                chart
                    .draw_series(DashedLineSeries::new([(x0, t), (x1, t)], 8, 5, RED.stroke_width(1)))
                    .map_err(|e| err(&e))?
                    .label(format!("check tolerance {t:.3} %"))
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
            }
            let mut front: Vec<(f64, f64)> = ok.iter().filter(|r| r.pareto).map(|r| (r.wall, y_of(r.error_pct))).collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut steps = vec![];
            for (i, p) in front.iter().enumerate() {
                if i > 0 {
                    steps.push((p.0, front[i - 1].1));
                }
                steps.push(*p);
            }
            chart
                .draw_series(LineSeries::new(steps, BLUE.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label("Pareto front")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
            let right = |x: f64| if xlog { (x.ln() - x0.ln()) / (x1.ln() - x0.ln()) > 0.62 } else { (x - x0) / (x1 - x0) > 0.62 };
            chart
                .draw_series(ok.iter().map(|r| {
                    let color = if !r.passed { RED } else if r.pareto { BLUE } else { BLACK };
                    let text = r.label.clone();
                    let dx = if right(r.wall) { -8 - 6 * text.len() as i32 } else { 8 };
                    EmptyElement::at((r.wall, y_of(r.error_pct))) + Circle::new((0, 0), 4, color.filled()) + Text::new(text, (dx, -12), ("sans-serif", 11))
                }))
                .map_err(|e| err(&e))?;
            chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).position(SeriesLabelPosition::UpperRight).draw().map_err(|e| err(&e))?;
        }};
    }
    match (xlog, ylog) {
        (true, true) => draw!(builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())),
        (true, false) => draw!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)),
        (false, true) => draw!(builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())),
        (false, false) => draw!(builder.build_cartesian_2d(x0..x1, y0..y1)),
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// One line of a velocity-profile figure: label, bin centres (m), values (m/s; NaN = no data).
pub type ProfileLine = (String, Vec<f64>, Vec<f64>);

const PALETTE: [RGBColor; 8] = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK, RGBColor(255, 140, 0), RGBColor(128, 0, 128)];

/// Time-averaged vertical particle velocity across the bed's width, one line per variant (bins
/// without data are gaps), with the measured peak as a horizontal line when given.
pub fn velocity_profiles(path: &Path, title: &str, lines: &[ProfileLine], measured_peak: Option<f64>) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let finite = || lines.iter().flat_map(|l| l.2.iter().copied()).filter(|v| v.is_finite());
    let v_max = finite().fold(measured_peak.unwrap_or(0.0), f64::max).max(0.1) * 1.15;
    let v_min = finite().fold(0.0, f64::min) * 1.15 - 0.05 * v_max;
    let x_min = lines.iter().flat_map(|l| l.1.first().copied()).fold(f64::INFINITY, f64::min);
    let x_max = lines.iter().flat_map(|l| l.1.last().copied()).fold(f64::NEG_INFINITY, f64::max);
    let (x_min, x_max) = if x_min < x_max { (x_min, x_max) } else { (0.0, 1.0) };
    let pad = 0.02 * (x_max - x_min);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x_min - pad..x_max + pad, v_min..v_max)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc("x across the width [m]").y_desc("time-averaged particle v_z [m/s]").draw().map_err(|e| err(&e))?;
    for (i, (label, x, v)) in lines.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        // one segment series per run of bins with data, so that empty bins are gaps
        let mut runs: Vec<Vec<(f64, f64)>> = vec![vec![]];
        for (xi, vi) in x.iter().zip(v) {
            match (vi.is_finite(), runs.last_mut()) {
                (true, Some(r)) => r.push((*xi, *vi)),
                (false, Some(r)) if !r.is_empty() => runs.push(vec![]),
                _ => {}
            }
        }
        for (k, r) in runs.into_iter().filter(|r| !r.is_empty()).enumerate() {
            let s = chart.draw_series(LineSeries::new(r.clone(), color.stroke_width(2))).map_err(|e| err(&e))?;
            if k == 0 {
                s.label(label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
            chart.draw_series(r.into_iter().map(|p| Circle::new(p, 3, color.filled()))).map_err(|e| err(&e))?;
        }
    }
    if let Some(m) = measured_peak {
        chart
            .draw_series(LineSeries::new(vec![(x_min - pad, m), (x_max + pad, m)], BLACK.mix(0.6).stroke_width(1)))
            .map_err(|e| err(&e))?
            .label(format!("measured peak {m} m/s (van Buijtenen et al.)"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.6)));
    }
    chart.draw_series(LineSeries::new(vec![(x_min - pad, 0.0), (x_max + pad, 0.0)], BLACK.mix(0.25))).map_err(|e| err(&e))?;
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).position(SeriesLabelPosition::UpperLeft).draw().map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Speed at which a snapshot's colour saturates, m/s.
pub const SNAPSHOT_V_SAT: f64 = 2.0;

/// Colour of a vertical velocity: blue (down) - white (at rest) - red (up), saturated at
/// +-SNAPSHOT_V_SAT.
pub fn vz_colour(vz: f64) -> RGBColor {
    let s = (vz / SNAPSHOT_V_SAT).clamp(-1.0, 1.0);
    let fade = |s: f64| (255.0 * (1.0 - s.abs())).round() as u8;
    if s >= 0.0 {
        RGBColor(255, fade(s), fade(s))
    } else {
        RGBColor(fade(s), fade(s), 255)
    }
}

/// A snapshot of the particle distribution as a PNG picture: sphere centres projected onto the
/// x-z plane over `x_range` x `z_range` (m), `px_per_mm` pixels per millimetre, each a disk of the
/// sphere's 3 mm coloured by its vertical velocity (vz_colour), on grey with the walls in black.
/// No text (plotters draws text into bitmaps only with a font library; the SVG figures carry
/// the labels): the file name carries the time.
pub fn particle_snapshot(path: &Path, x: &[[f64; 3]], v: &[[f64; 3]], x_range: (f64, f64), z_range: (f64, f64), px_per_mm: f64) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let w = ((x_range.1 - x_range.0) * 1e3 * px_per_mm).round().max(1.0) as u32;
    let h = ((z_range.1 - z_range.0) * 1e3 * px_per_mm).round().max(1.0) as u32;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&RGBColor(200, 200, 200)).map_err(|e| err(&e))?;
        let px = |p: &[f64; 3]| -> (i32, i32) {
            (((p[0] - x_range.0) * 1e3 * px_per_mm) as i32, (h as f64 - (p[2] - z_range.0) * 1e3 * px_per_mm) as i32)
        };
        let r = (1.5 * px_per_mm).round().max(1.0) as i32;
        // slowest first, so the moving spheres show on top
        let mut order: Vec<usize> = (0..x.len()).filter(|i| x[*i][2] >= z_range.0 && x[*i][2] <= z_range.1).collect();
        order.sort_by(|a, b| v[*a][2].abs().total_cmp(&v[*b][2].abs()));
        for i in order {
            root.draw(&Circle::new(px(&x[i]), r, vz_colour(v[i][2]).filled())).map_err(|e| err(&e))?;
        }
        root.draw(&Rectangle::new([(0, 0), (w as i32 - 1, h as i32 - 1)], BLACK.stroke_width(2))).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| err(&e))?;
    writer.write_image_data(&buf).map_err(|e| err(&e))?;
    writer.finish().map_err(|e| err(&e))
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

/// One panel of a grey-scale image: `width` x `height` values in [0, 1], row-major, row 0 at
/// the bottom.
pub struct GreyPanel<'a> {
    pub width: usize,
    pub height: usize,
    pub values: &'a [f64],
}

/// Panels side by side (bottoms aligned, `gap` white pixels between), 0 white, 1 black: a
/// time-averaged particle distribution reads like the averaged photograph it stands for.
pub fn grey_panels(path: &Path, panels: &[GreyPanel], gap: usize) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let h = panels.iter().map(|p| p.height).max().unwrap_or(1).max(1);
    let w = (panels.iter().map(|p| p.width).sum::<usize>() + gap * panels.len().saturating_sub(1)).max(1);
    let mut buf = vec![255u8; w * h];
    let mut left = 0;
    for p in panels {
        for j in 0..p.height {
            let row = h - 1 - j;
            for i in 0..p.width {
                let v = p.values[j * p.width + i].clamp(0.0, 1.0);
                buf[row * w + left + i] = (255.0 * (1.0 - v)).round() as u8;
            }
        }
        left += p.width + gap;
    }
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| err(&e))?;
    writer.write_image_data(&buf).map_err(|e| err(&e))?;
    writer.finish().map_err(|e| err(&e))
}
