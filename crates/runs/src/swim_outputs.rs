//! The outputs of a swimming run's series ([`swimmer::series`]): `samples.csv`, the summary's values and
//! the Fig. 4 analogue plots (definitions in `docs/OUTPUTS.md`).

use crate::error::{Result, RunError};
use serde_json::json;
use std::path::Path;

use cases::swim_case::SwimCase;
use render::plot::{Figure, PALETTE, Series as Line, Style, write_png};
use swimmer::glide::GlideCurve;
use swimmer::series::{Series, cycle_means, split_residual};
use swimmer::{Pose, Sample};

/// The name of a column or summary key for a run of `dimension`: as written (per metre of depth:
/// `_N_m`, `_W_m`, `_J_m`, `_kg_m`) in 2D; in 3D with the per-depth `_m` dropped (N, W, J, kg).
pub fn per_dimension(name: &str, dimension: usize) -> String {
    if dimension == 3 {
        for unit in ["_N_m", "_W_m", "_J_m", "_kg_m"] {
            if let Some(stem) = name.strip_suffix(unit) {
                return format!("{stem}{}", &unit[..unit.len() - 2]);
            }
        }
    }
    name.to_string()
}

/// The units note of a run of `dimension`.
fn units(dimension: usize) -> &'static str {
    if dimension == 3 {
        "SI (3D: N, W, J, kg)"
    } else {
        "SI, per unit depth (2D)"
    }
}

/// Every step of `series` as CSV: raw SI columns, filtered columns and dimensionless ones.
pub fn csv(series: &Series) -> String {
    let this = series;
    let head = [
        "time_s",
        "cycles",
        "x_m",
        "y_m",
        "heading_rad",
        "speed_m_s",
        "velocity_y_m_s",
        "angular_velocity_rad_s",
        "pressure_thrust_N_m",
        "pressure_drag_N_m",
        "shear_thrust_N_m",
        "shear_drag_N_m",
        "thrust_N_m",
        "drag_N_m",
        "force_x_N_m",
        "force_y_N_m",
        "hydro_power_W_m",
        "body_power_W_m",
        "power_W_m",
        "energy_J_m",
        "energy_balance_J_m",
        "distance_m",
        "cost_of_transport",
        "efficiency",
        "drag_coefficient",
        "reynolds",
        "speed_filtered_m_s",
        "thrust_filtered_N_m",
        "drag_filtered_N_m",
        "power_filtered_W_m",
        "U_star",
        "P_star",
        "T_star",
        "D_star",
        "efficiency_filtered",
        "drag_coefficient_filtered",
        "beta",
        "pressure_cycles_1",
        "pressure_cycles_2",
        "unconverged_solves",
        "inertial_force_filtered_N_m",
        "split_residual_filtered_N_m",
    ];
    let dim = this.dimension();
    let mut out = format!(
        "# burstcoast swimming run; {}; U_ref = {} m/s, L = {} m, rho = {} kg/m3, nu = {} m2/s, f = {} Hz, A = {} L\n",
        units(dim),
        this.reference_speed(),
        this.length(),
        this.density(),
        this.viscosity(),
        this.frequency(),
        this.amplitude()
    );
    let head: Vec<String> = head.iter().map(|h| per_dimension(h, dim)).collect();
    out += &head.join(",");
    out.push('\n');
    let (rho, l, u) = (
        this.density(),
        this.reference_area(),
        this.reference_speed(),
    );
    let inertial = this.inertial_force();
    for (k, s) in this.samples().iter().enumerate() {
        let (uf, tf, df, pf) = (
            this.speed_filtered()[k],
            this.thrust_filtered()[k],
            this.drag_filtered()[k],
            this.power_filtered()[k],
        );
        let row = [
            s.time,
            s.time * this.frequency(),
            s.position[0],
            s.position[1],
            s.heading,
            s.speed,
            s.velocity[1],
            s.angular_velocity,
            s.pressure_thrust,
            s.pressure_drag,
            s.shear_thrust,
            s.shear_drag,
            s.thrust(),
            s.drag(),
            s.force[0],
            s.force[1],
            s.hydro_power,
            s.body_power,
            s.power(),
            s.energy,
            s.energy_balance,
            s.distance,
            this.cot(s),
            s.thrust() * s.speed / s.power(),
            this.drag_coefficient(s.drag(), s.speed, s.wetted),
            s.speed * l / this.viscosity(),
            uf,
            tf,
            df,
            pf,
            uf / u,
            pf / (rho * u * u * u * l),
            tf / (rho * u * u * l),
            df / (rho * u * u * l),
            tf * uf / pf,
            this.drag_coefficient(df, uf, s.wetted),
            this.beta(k),
            s.cycles[0] as f64,
            s.cycles[1] as f64,
            s.unconverged as f64,
            inertial[k],
            tf - df - inertial[k],
        ];
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
        out += &cells.join(",");
        out.push('\n');
    }
    out
}

/// The JSON summary of `series`: terminal values, scales and provenance.
pub fn summary(series: &Series, case: &SwimCase, path: &Path) -> serde_json::Value {
    let this = series;
    let last = this.samples().last().copied().unwrap_or_default();
    let k = this.samples().len() - 1;
    let period = 1.0 / this.frequency();
    let means = cycle_means(this.samples(), period, |s| s.speed);
    let power = cycle_means(this.samples(), period, Sample::power);
    let thrust = cycle_means(this.samples(), period, Sample::thrust);
    let end = last.time;
    let split = split_residual(this.samples(), this.mass(), end - period, end);
    let late = (0.8 * end, end + 1.0);
    let burst_end = this.stop().min(end);
    // The split over the last whole tail beat of the undulation (a bout's last burst cycle), where
    // the thrust it is compared with is the burst's, not the coast's.
    let burst_split = (burst_end >= period).then(|| {
        let (a, b) = (burst_end - period, burst_end);
        let residual = split_residual(this.samples(), this.mass(), a, b);
        let thrust = this.mean_over(a, b, |k| this.samples()[k].thrust());
        (residual, residual / thrust)
    });
    let beta = |a: f64, b: f64| {
        let v = this.mean_over(a, b, |k| this.beta(k));
        if v.is_finite() { Some(v) } else { None }
    };
    let mut out = json!({
        "case": path.display().to_string(),
        "late_speed_m_s": this.mean_over(late.0, late.1, |k| this.samples()[k].speed),
        "late_drag_N_m": this.mean_over(late.0, late.1, |k| this.drag_filtered()[k]),
        "late_drag_coefficient": this.mean_over(late.0, late.1, |k| {
            this.drag_coefficient(this.drag_filtered()[k], this.speed_filtered()[k], this.samples()[k].wetted)
        }),
        "beta_first_cycle": beta(0.0, period),
        "beta_last_burst_cycle": beta(burst_end - period, burst_end),
        "beta_coast": if this.stop() < end { beta(this.stop() + period, end) } else { None },
        "version": env!("CARGO_PKG_VERSION"),
        "units": units(this.dimension()),
        "steps": k,
        "time_s": last.time,
        "reference_speed_m_s": this.reference_speed(),
        "reference_speed_L_s": this.reference_speed() / this.length(),
        "final_speed_filtered_m_s": this.speed_filtered()[k],
        "last_cycle_mean_speed_m_s": means.last(),
        "last_cycle_mean_power_W_m": power.last(),
        "last_cycle_mean_thrust_N_m": thrust.last(),
        "last_cycle_split_residual_N_m": split,
        "last_cycle_split_residual_of_thrust": split / thrust.last().copied().unwrap_or(f64::NAN),
        "last_burst_cycle_split_residual_N_m": burst_split.map(|s| s.0),
        "last_burst_cycle_split_residual_of_thrust": burst_split.map(|s| s.1),
        "distance_m": last.distance,
        "energy_J_m": last.energy,
        "energy_balance_J_m": last.energy_balance,
        "pressure_unconverged_solves": this.samples().iter().map(|s| s.unconverged).sum::<usize>(),
        "cost_of_transport": this.cot(&last),
        "tail_amplitude_L": this.amplitude(),
        "mass_kg_m": this.mass(),
        "reynolds_wave": this.frequency() * this.length() * this.length() / this.viscosity(),
        "swimming_number": this.frequency() * this.amplitude() * this.length() * this.length() / this.viscosity(),
        "cells_per_length": case.window.cells_per_length,
        "refinement": case.refinement.as_ref().map(|r| json!({
            "levels": r.levels,
            "band_cells": r.band,
            "margin_L": r.margin,
            "finest_cells_per_length": case.window.cells_per_length << r.levels,
        })),
        "frequency_Hz": this.frequency(),
        "alpha": case.kinematics.alpha,
        "dimension": this.dimension(),
        "body": body(this),
    });
    if this.dimension() == 3 {
        out["held"] = held(this);
    }
    let Some(map) = out.as_object_mut() else {
        return out;
    };
    let renamed: serde_json::Map<String, serde_json::Value> = std::mem::take(map)
        .into_iter()
        .map(|(k, v)| (per_dimension(&k, this.dimension()), v))
        .collect();
    serde_json::Value::Object(renamed)
}

/// The body's size and inertia: area (2D, per metre of depth) or volume (3D), wetted perimeter or
/// area, mass and the moment of inertia about the vertical axis through the centre of mass, of the
/// straight body.
fn body(s: &Series) -> serde_json::Value {
    let d = s.shape().at(0.0);
    let rho = s.density();
    let wetted = s.samples().first().map_or(f64::NAN, |x| x.wetted);
    if s.dimension() == 3 {
        json!({
            "volume_m3": d.measure(),
            "wetted_area_m2": wetted,
            "mass_kg": rho * d.measure(),
            "yaw_moment_of_inertia_kg_m2": rho * d.polar_moment(),
        })
    } else {
        json!({
            "area_m2": d.measure(),
            "wetted_perimeter_m": wetted,
            "mass_kg_m": rho * d.measure(),
            "yaw_moment_of_inertia_kg_m": rho * d.polar_moment(),
        })
    }
}

/// The largest force and moments that held a 3D fish in its plane, beside its largest thrust.
fn held(s: &Series) -> serde_json::Value {
    let most =
        |f: &dyn Fn(&Sample) -> f64| s.samples().iter().map(|x| f(x).abs()).fold(0.0, f64::max);
    json!({
        "max_heave_force_N": most(&|x| x.held_force),
        "max_roll_moment_Nm": most(&|x| x.held_moment[0]),
        "max_pitch_moment_Nm": most(&|x| x.held_moment[1]),
        "max_thrust_N": most(&Sample::thrust),
    })
}

/// The Fig. 4 analogue panels as PNG and SVG.
pub fn write_plots(series: &Series, dir: &Path) -> Result<()> {
    let s = series;
    let cycles: Vec<f64> = s.samples().iter().map(|x| x.time * s.frequency()).collect();
    let (rho, l, u) = (s.density(), s.reference_area(), s.reference_speed());
    let line = |label: &str, ys: Vec<f64>, c: usize, xs: &[f64]| Line {
        label: label.to_string(),
        points: xs
            .iter()
            .copied()
            .zip(ys)
            .filter(|p| p.1.is_finite())
            .collect(),
        style: Style::Line,
        color: PALETTE[c],
    };
    let ustar: Vec<f64> = s.speed_filtered().iter().map(|v| v / u).collect();
    let area = if s.dimension() == 3 { "L²" } else { "L" };
    let (p_star, t_star, d_star) = (
        format!("P* = P / (ρ U_ref³ {area});  η"),
        format!("T* = T / (ρ U_ref² {area})"),
        format!("D* = D / (ρ U_ref² {area})"),
    );
    let panels = [
        (
            "fig4b_speed",
            "U* versus tail-beat cycles",
            "tail-beat cycles t f",
            "U* = U / U_ref",
            vec![
                line(
                    "raw",
                    s.samples().iter().map(|x| x.speed / u).collect(),
                    3,
                    &cycles,
                ),
                line("filtered", ustar.clone(), 0, &cycles),
            ],
        ),
        (
            "fig4c_cot",
            "accumulated cost of transport",
            "tail-beat cycles t f",
            "Ω* = E / (m g S)",
            vec![line(
                "Ω*",
                s.samples().iter().map(|x| s.cot(x)).collect(),
                0,
                &cycles,
            )],
        ),
        (
            "fig4d_power",
            "P* and η versus tail-beat cycles",
            "tail-beat cycles t f",
            p_star.as_str(),
            vec![
                line(
                    "P* filtered",
                    s.power_filtered()
                        .iter()
                        .map(|p| p / (rho * u * u * u * l))
                        .collect(),
                    0,
                    &cycles,
                ),
                line(
                    "η filtered",
                    (0..cycles.len())
                        .map(|k| {
                            s.thrust_filtered()[k] * s.speed_filtered()[k] / s.power_filtered()[k]
                        })
                        .collect(),
                    1,
                    &cycles,
                ),
            ],
        ),
        (
            "fig4f_thrust",
            "T* versus tail-beat cycles",
            "tail-beat cycles t f",
            t_star.as_str(),
            vec![
                line(
                    "pressure + shear, raw",
                    s.samples()
                        .iter()
                        .map(|x| x.thrust() / (rho * u * u * l))
                        .collect(),
                    3,
                    &cycles,
                ),
                line(
                    "filtered",
                    s.thrust_filtered()
                        .iter()
                        .map(|v| v / (rho * u * u * l))
                        .collect(),
                    0,
                    &cycles,
                ),
            ],
        ),
        (
            "fig4h_drag",
            "D* versus tail-beat cycles",
            "tail-beat cycles t f",
            d_star.as_str(),
            vec![
                line(
                    "pressure + shear, raw",
                    s.samples()
                        .iter()
                        .map(|x| x.drag() / (rho * u * u * l))
                        .collect(),
                    3,
                    &cycles,
                ),
                line(
                    "filtered",
                    s.drag_filtered()
                        .iter()
                        .map(|v| v / (rho * u * u * l))
                        .collect(),
                    1,
                    &cycles,
                ),
            ],
        ),
        (
            "fig4g_thrust_drag_speed",
            "T* and D* versus U*",
            "U*",
            "T*, D*",
            vec![
                line(
                    "T* filtered",
                    s.thrust_filtered()
                        .iter()
                        .map(|v| v / (rho * u * u * l))
                        .collect(),
                    0,
                    &ustar,
                ),
                line(
                    "D* filtered",
                    s.drag_filtered()
                        .iter()
                        .map(|v| v / (rho * u * u * l))
                        .collect(),
                    1,
                    &ustar,
                ),
            ],
        ),
        (
            "fig4i_drag_coefficient",
            "drag coefficient versus U*",
            "U*",
            "C_D = 2D / (ρ U² S_wet)",
            vec![line(
                "C_D filtered",
                (0..cycles.len())
                    .map(|k| {
                        s.drag_coefficient(
                            s.drag_filtered()[k],
                            s.speed_filtered()[k],
                            s.samples()[k].wetted,
                        )
                    })
                    .collect(),
                0,
                &ustar,
            )],
        ),
    ];
    let mut panels = Vec::from(panels);
    panels.push((
        "fig4a_body_axis",
        "body axis sequences (blue: burst, grey: coast)",
        "x / L (lab)",
        "y / L (lab)",
        body_axes(s),
    ));
    if s.glide().is_some() {
        panels.push((
            "fig4i_beta",
            "drag amplification versus tail-beat cycles",
            "tail-beat cycles t f",
            "β = C_D / C_D,glide(Re)",
            vec![line(
                "β filtered",
                (0..cycles.len()).map(|k| s.beta(k)).collect(),
                0,
                &cycles,
            )],
        ));
    }
    for (name, title, x, y, series) in panels {
        let fig = Figure {
            title: title.to_string(),
            x_label: x.to_string(),
            y_label: y.to_string(),
            series,
        };
        write_png(&fig, &dir.join(format!("{name}.png")))?;
        render::write_atomic(
            &dir.join(format!("{name}.svg")),
            render::plot::svg(&fig)?.as_bytes(),
        )?;
    }
    Ok(())
}

/// Snapshots of the body axis in the lab (body lengths), 40 over the run (Fig. 4 a): the midline of
/// the kinematics at each sample's time placed at its centroid and heading.
fn body_axes(s: &Series) -> Vec<Line> {
    let l = s.length();
    let end = s.samples().last().map_or(0.0, |x| x.time);
    let mut out = Vec::new();
    let (mut burst, mut coast) = (false, false);
    for j in 0..=40 {
        let t = end * j as f64 / 40.0;
        let Some(x) = s
            .samples()
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
        else {
            continue;
        };
        let pose = Pose {
            centre: x.position,
            heading: x.heading,
        };
        let d = s.shape().at(x.time);
        let points = d
            .midline()
            .iter()
            .step_by(4)
            .map(|m| {
                let p = pose.to_lab(m.position);
                (p[0] / l, p[1] / l)
            })
            .collect();
        let in_burst = x.time <= s.stop();
        let first = if in_burst {
            !std::mem::replace(&mut burst, true)
        } else {
            !std::mem::replace(&mut coast, true)
        };
        out.push(Line {
            label: match (first, in_burst) {
                (true, true) => "burst".to_string(),
                (true, false) => "coast".to_string(),
                _ => String::new(),
            },
            points,
            style: Style::Line,
            color: if in_burst { PALETTE[0] } else { PALETTE[3] },
        });
    }
    out
}

/// The tow sweep's C_D,glide against Re with its power-law fit, as PNG and SVG.
pub fn write_glide_plot(points: &[(f64, f64)], fit: &GlideCurve, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| RunError::io(format!("cannot create {}", dir.display()), e))?;
    let (lo, hi) = fit.range;
    let curve: Vec<(f64, f64)> = (0..=50)
        .map(|i| {
            let re = lo * (hi / lo).powf(i as f64 / 50.0);
            (re, fit.coefficient(re))
        })
        .collect();
    let fig = Figure {
        title: format!(
            "steady glide: C_D = {:.3} Re^-{:.3} (R² = {:.4})",
            fit.prefactor, fit.exponent, fit.r_squared
        ),
        x_label: "Re = U L / ν".to_string(),
        y_label: "C_D,glide = 2D / (ρ U² S_wet)".to_string(),
        series: vec![
            Line {
                label: "tows".to_string(),
                points: points.to_vec(),
                style: Style::CircleLine,
                color: PALETTE[0],
            },
            Line {
                label: "power-law fit".to_string(),
                points: curve,
                style: Style::Line,
                color: PALETTE[1],
            },
        ],
    };
    write_png(&fig, &dir.join("glide.png"))?;
    Ok(render::write_atomic(
        &dir.join("glide.svg"),
        render::plot::svg(&fig)?.as_bytes(),
    )?)
}
