//! Swimming cases run into an output folder: steps a [`swimmer::Swimmer`], logs every step, saves
//! checkpoints, and at the end writes the filtered and dimensionless series, a JSON summary, the
//! Fig. 4 plots, vorticity pictures and an animated GIF.
//!
//! Output directory:
//! `samples.csv` (every step, raw and filtered, SI and dimensionless), `summary.json`,
//! `plots/fig4*.png|svg`, `vorticity/t-*.png` (Fig. 3 analogue), `vorticity.gif`,
//! `fields/*.vti` at the case's field times, `checkpoints/step-*.ckpt` (flow fields, then the
//! run's state packed into one more array), `frames/` (the GIF's frames until it is written).

use std::path::{Path, PathBuf};

use crate::checkpoint::{Checkpoint, hash_bytes};
use crate::error::{Result, RunError};
use crate::monitor::Monitor;
use crate::swim_outputs::{per_dimension, write_plots};
use crate::{Outcome, RunOptions, StopReason};
use cases::swim_case::{MotionSpec, SwimCase};
use render::vortex_cores::{self, View};
use render::vorticity::{Frame, GifRecorder, write_png};
use render::write_atomic;
use swimmer::glide::GlideCurve;
use swimmer::series::Series;
use swimmer::swim::{FlowFields, SwimState};
use swimmer::{Fish, Pose, Sample, Swimmer};

/// Pixels per cell of the vorticity pictures.
const PICTURE_SCALE: u32 = 2;
/// Every how many GIF frames a PNG snapshot is also written.
const PNG_EVERY: u64 = 10;

/// Runs the swimming case `case` (loaded from `case_path`) into `out` (or, for a tow sweep, one tow
/// per speed and the glide curve).
pub fn run(
    case: &SwimCase,
    case_path: &Path,
    out: &Path,
    options: &RunOptions,
    monitor: &dyn Monitor,
) -> Result<Outcome> {
    if let MotionSpec::TowSweep { speeds, travel } = &case.motion {
        return sweep(case, speeds, *travel, case_path, out, options, monitor);
    }
    let glide = match &case.run.glide {
        Some(p) => {
            let path = case_path.parent().unwrap_or(Path::new(".")).join(p);
            Some(read_glide(&path)?)
        }
        None => None,
    };
    let run = SwimRun {
        case,
        case_path,
        out,
        resume: options.resume,
        stop_after: options.stop_after,
        glide,
        monitor,
        label: "",
    };
    run_case(&run)
}

/// One swimming run to do.
pub struct SwimRun<'a> {
    /// The case.
    pub case: &'a SwimCase,
    /// Its file, as named in messages and in the summary.
    pub case_path: &'a Path,
    /// Output directory.
    pub out: &'a Path,
    /// Continue from the last checkpoint in `out` (or start afresh if there is none).
    pub resume: bool,
    /// Stop after this many steps, as a killed run would.
    pub stop_after: Option<u64>,
    /// The steady-glide curve for β, if any.
    pub glide: Option<GlideCurve>,
    /// Where the run reports its progress and notes, and learns whether to stop.
    pub monitor: &'a dyn Monitor,
    /// Label of its progress display (empty for a single run).
    pub label: &'a str,
}

/// Runs one case into its directory: [`Outcome::Summary`] with the summary when it reaches its end,
/// [`Outcome::Stopped`] when `stop_after` or the monitor stops it first.
pub fn run_case(run: &SwimRun) -> Result<Outcome> {
    if run.case.dimension == 3 {
        run_in::<3>(run)
    } else {
        run_in::<2>(run)
    }
}

/// [`run_case`] for a fish of dimension `D`.
fn run_in<const D: usize>(run: &SwimRun) -> Result<Outcome>
where
    Fish: flow::Body<D>,
{
    let case = run.case;
    let in_case = |e: cases::CaseError| RunError::Case(e.in_file(run.case_path));
    let setup = case.setup().map_err(in_case)?;
    let mut swimmer = Swimmer::<D>::new(setup).map_err(|e| in_case(e.into()))?;
    let dirs = Dirs {
        root: run.out.to_path_buf(),
    };
    crate::forces_log::check_out_dir(&dirs.root, dirs.holds_run(), run.resume)?;
    let hash = case.hash();
    let mut control = case.controller().map_err(in_case)?;
    let mut samples = vec![swimmer.last()];
    let mut restored = None;
    if run.resume
        && let Some((path, ckpt)) = latest(&dirs, &hash, run.monitor)?
    {
        let step = ckpt.step;
        let (state, fields) =
            unpack(ckpt).map_err(|why| RunError::Refused(format!("{}: {why}", path.display())))?;
        let text = std::fs::read_to_string(dirs.samples_raw()).map_err(|e| {
            RunError::io(format!("{}: cannot read", dirs.samples_raw().display()), e)
        })?;
        samples = read_samples(&text, step)?;
        if samples.len() as u64 != step + 1 {
            return Err(RunError::Refused(format!(
                "{}: holds {} steps, the checkpoint {step}; cannot resume",
                dirs.samples_raw().display(),
                samples.len().saturating_sub(1)
            )));
        }
        restored = Some((path, state, fields));
    }
    // The gait's state is a function of the samples: replaying them recovers the phase (and the
    // envelope the fish is rebuilt with) of the run that wrote the checkpoint.
    if let Some(c) = control.as_mut() {
        for s in &samples {
            c.update(crate::gait_outputs::reading(s))
                .map_err(|e| in_case(e.into()))?;
        }
        swimmer
            .set_envelope(c.envelope())
            .map_err(|e| in_case(e.into()))?;
    }
    if let Some((path, state, fields)) = restored {
        swimmer
            .restore(state, fields)
            .map_err(|e| RunError::Refused(format!("{}: {e}", path.display())))?;
    }
    for d in [
        dirs.checkpoints(),
        dirs.frames(),
        dirs.pictures(),
        dirs.fields(),
        dirs.plots(),
    ] {
        std::fs::create_dir_all(&d)
            .map_err(|e| RunError::io(format!("cannot create {}", d.display()), e))?;
    }
    let f = case.kinematics.frequency;
    let limit = case.run.vorticity_limit.unwrap_or(20.0 * f);
    let progress = run
        .monitor
        .progress(run.label, swimmer.last().time, case.run.duration);
    let mut next_checkpoint = due(swimmer.last().time, case.run.checkpoint_interval) + 1;
    // Pictures and fields are written at the top of the loop, for the state a step starts from,
    // so a checkpoint taken after step n holds those of the states up to step n − 1 only: a resume
    // continues after the outputs of the second-last sample (the last one's come next).
    let previous = samples.len().checked_sub(2).map(|k| samples[k].time);
    let mut next_picture = previous.map_or(0, |t| due(t, case.run.picture_interval) + 1);
    let mut next_field = case
        .run
        .field_times
        .iter()
        .filter(|&&tf| previous.is_some_and(|t| tf <= t + 1e-12))
        .count();
    let mut steps_here = 0u64;
    loop {
        let now = swimmer.last().time;
        if next_picture as f64 * case.run.picture_interval <= now + 1e-12 {
            let frame = frame(&swimmer, case.run.picture_levels);
            save_frame(&dirs.frame(next_picture), &frame)?;
            if next_picture % PNG_EVERY == 0 {
                let png = dirs.pictures().join(format!("t-{:08.4}.png", frame.time));
                write_png(&png, &frame, limit, PICTURE_SCALE, true)?;
            }
            next_picture += 1;
        }
        if let Some(&tf) = case.run.field_times.get(next_field)
            && tf <= now + 1e-12
        {
            for (l, bytes) in crate::flow_run::snapshot(swimmer.simulation())
                .iter()
                .enumerate()
            {
                let dir = match l {
                    0 => dirs.fields(),
                    l => dirs.fields().join(format!("level-{l}")),
                };
                write_atomic(&dir.join(format!("t-{tf:08.4}.vti")), bytes)?;
            }
            if let Some(volume) = core_volume(&swimmer) {
                let q_level = case.run.q_level.unwrap_or((limit / 8.0).powi(2));
                std::fs::create_dir_all(dirs.cores()).map_err(|e| {
                    RunError::io(format!("cannot create {}", dirs.cores().display()), e)
                })?;
                vortex_cores::write_png(
                    &dirs.cores().join(format!("t-{tf:08.4}.png")),
                    &volume,
                    q_level,
                    limit,
                    &View::default(),
                )?;
            }
            next_field += 1;
        }
        if now >= case.run.duration - 1e-12
            || terminal(&samples, case)
            || control.as_ref().is_some_and(|c| c.done())
        {
            break;
        }
        let s = swimmer.step().map_err(|e| RunError::Failed {
            error: Box::new(RunError::Swimmer(e)),
            kept: kept_checkpoint(&dirs, swimmer.simulation().steps()),
        })?;
        samples.push(s);
        steps_here += 1;
        if let Some(c) = control.as_mut()
            && let Some(envelope) = c
                .update(crate::gait_outputs::reading(&s))
                .map_err(|e| in_case(e.into()))?
        {
            swimmer
                .set_envelope(envelope)
                .map_err(|e| in_case(e.into()))?;
        }
        progress.update(samples.len() as u64 - 1, s.time, s.time - now);
        if s.time >= next_checkpoint as f64 * case.run.checkpoint_interval - 1e-12 {
            checkpoint(&dirs, &hash, &swimmer, &samples)?;
            next_checkpoint = due(s.time, case.run.checkpoint_interval) + 1;
        }
        let reason = if run.stop_after.is_some_and(|n| steps_here >= n) {
            Some(StopReason::StepLimit)
        } else if run.monitor.interrupted() {
            Some(StopReason::Interrupted)
        } else {
            None
        };
        if let Some(reason) = reason {
            progress.finish();
            return Ok(Outcome::Stopped {
                steps: steps_here,
                time: s.time,
                reason,
            });
        }
    }
    progress.finish();
    checkpoint(&dirs, &hash, &swimmer, &samples)?;
    let series = Series::new(&samples, swimmer.setup(), swimmer.mass(), run.glide)
        .map_err(|e| RunError::Data(format!("low-pass filter of the run: {e}")))?;
    write_atomic(
        &dirs.root.join("samples.csv"),
        crate::swim_outputs::csv(&series).as_bytes(),
    )?;
    let mut summary = crate::swim_outputs::summary(&series, case, run.case_path);
    if let Some(refinement) = summary.get_mut("refinement").filter(|r| r.is_object()) {
        refinement["regrids"] = swimmer.regrids().into();
        let h = swimmer.simulation().hierarchy();
        let cells: Vec<usize> = (0..h.levels()).map(|l| h.grid(l).cells()).collect();
        refinement["cells_per_level_at_end"] = cells.into();
    }
    if let Some(c) = &control {
        let mass = swimmer.mass();
        write_atomic(
            &dirs.root.join("bouts.csv"),
            crate::gait_outputs::bouts_csv(c, mass, D).as_bytes(),
        )?;
        summary["gait"] = crate::gait_outputs::summary(c, mass, case.fish.length, D);
    }
    write_atomic(
        &dirs.root.join("summary.json"),
        (pretty(&summary)? + "\n").as_bytes(),
    )?;
    write_plots(&series, &dirs.plots())?;
    write_gif(&dirs, next_picture, limit)?;
    Ok(Outcome::Summary(summary))
}

/// `value` as indented JSON.
fn pretty(value: &serde_json::Value) -> Result<String> {
    serde_json::to_string_pretty(value).map_err(|e| RunError::Data(format!("summary: {e}")))
}

/// A tow at each speed (`DIR/tow-NN`, each resumable and skipped once done), then `glide.csv`,
/// `glide_fit.json` and `plots/glide.png|svg`.
fn sweep(
    case: &SwimCase,
    speeds: &[f64],
    travel: f64,
    case_path: &Path,
    root: &Path,
    options: &RunOptions,
    monitor: &dyn Monitor,
) -> Result<Outcome> {
    let glide_csv = root.join("glide.csv");
    if glide_csv.exists() && !options.resume {
        return Err(RunError::Refused(format!(
            "--out {}: already holds a tow sweep; pass --resume to continue it, or choose another directory",
            root.display()
        )));
    }
    let mut rows = Vec::new();
    for (k, &speed) in speeds.iter().enumerate() {
        let out = root.join(format!("tow-{k:02}"));
        let done = out.join("summary.json");
        let summary: serde_json::Value = if done.exists() {
            let text = std::fs::read_to_string(&done)
                .map_err(|e| RunError::io(format!("{}: cannot read", done.display()), e))?;
            serde_json::from_str(&text)
                .map_err(|e| RunError::Data(format!("{}: not a summary: {e}", done.display())))?
        } else {
            let tow = case.tow_at(speed, travel);
            let run = SwimRun {
                case: &tow,
                case_path,
                out: &out,
                resume: out.exists(),
                stop_after: options.stop_after,
                glide: None,
                monitor,
                label: "",
            };
            match run_case(&run)? {
                Outcome::Summary(s) => s,
                stopped => return Ok(stopped),
            }
        };
        let get = |key: &str| {
            summary[key]
                .as_f64()
                .ok_or_else(|| RunError::Data(format!("{}: has no {key}", done.display())))
        };
        let re = speed * case.fish.length / case.fluid.viscosity;
        rows.push([
            speed,
            re,
            get(&per_dimension("late_drag_N_m", case.dimension))?,
            get("late_drag_coefficient")?,
        ]);
    }
    let per_depth = if case.dimension == 3 {
        "3D"
    } else {
        "2D, per unit depth"
    };
    let mut text = format!(
        "# steady-glide drag of the straight body per tow: mean over the last fifth of each tow; {per_depth}\n\
         speed_m_s,reynolds,{},drag_coefficient\n",
        per_dimension("drag_N_m", case.dimension)
    );
    for r in &rows {
        text += &format!("{:?},{:?},{:?},{:?}\n", r[0], r[1], r[2], r[3]);
    }
    write_atomic(&glide_csv, text.as_bytes())?;
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r[1], r[3])).collect();
    let fit = GlideCurve::fit(&points).map_err(|e| RunError::Data(e.to_string()))?;
    let json = serde_json::json!({
        "law": "C_D = prefactor * Re^(-exponent), Re = U L / nu, C_D = 2 D / (rho U^2 S_wet)",
        "prefactor": fit.prefactor,
        "exponent": fit.exponent,
        "r_squared": fit.r_squared,
        "reynolds_range": [fit.range.0, fit.range.1],
        "tows": rows.len(),
    });
    write_atomic(
        &root.join("glide_fit.json"),
        (pretty(&json)? + "\n").as_bytes(),
    )?;
    crate::swim_outputs::write_glide_plot(&points, &fit, &root.join("plots"))?;
    Ok(Outcome::Summary(json))
}

/// The glide curve fitted to a `glide.csv` of a tow sweep.
fn read_glide(path: &Path) -> Result<GlideCurve> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| RunError::io(format!("run.glide: cannot read {}", path.display()), e))?;
    let mut points = Vec::new();
    for (k, line) in text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .enumerate()
    {
        let v: Vec<f64> = line
            .split(',')
            .map(str::parse)
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| {
                RunError::Data(format!("run.glide: {} line {}: {e}", path.display(), k + 3))
            })?;
        if v.len() != 4 {
            return Err(RunError::Data(format!(
                "run.glide: {} line {}: expected 4 columns",
                path.display(),
                k + 3
            )));
        }
        points.push((v[1], v[3]));
    }
    GlideCurve::fit(&points)
        .map_err(|e| RunError::Data(format!("run.glide: {}: {e}", path.display())))
}

/// Whether the cycle-averaged speed has settled (the case's terminal rule).
fn terminal(samples: &[Sample], case: &SwimCase) -> bool {
    let Some(tol) = case.run.terminal_tolerance else {
        return false;
    };
    let period = 1.0 / case.kinematics.frequency;
    let means = swimmer::series::cycle_means(samples, period, |s| s.speed);
    match means.as_slice() {
        [.., a, b] => *b > 0.0 && ((b - a) / b).abs() < tol,
        _ => false,
    }
}

/// Which checkpoint a run that failed after step `step` keeps: the newest one in its folder.
fn kept_checkpoint(dirs: &Dirs, step: u64) -> String {
    let newest = std::fs::read_dir(dirs.checkpoints())
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ckpt"))
        .max();
    match newest {
        Some(p) => format!("last good checkpoint: {}", p.display()),
        None => format!("no checkpoint was written before step {step}"),
    }
}

/// Interval index of time `t`.
fn due(t: f64, interval: f64) -> u64 {
    (t / interval + 1e-9).floor().max(0.0) as u64
}

/// Most cells across a vorticity picture of a refined window (the finest level is sampled down to it).
const PICTURE_WIDTH: usize = 800;

/// The vorticity picture of the current flow: ω_z and the body mask, in 3D on the horizontal
/// plane z = 0 the fish swims in, each cell from the finest level that holds it; with `levels`, the
/// refined levels' boxes outlined.
fn frame<const D: usize>(swimmer: &Swimmer<D>, levels: bool) -> Frame
where
    Fish: flow::Body<D>,
{
    let sim = swimmer.simulation();
    let g = sim.hierarchy().grid(0);
    let outlines = if levels {
        (1..sim.hierarchy().levels())
            .map(|l| {
                let b = sim.hierarchy().grid(l);
                let x = b.origin[0] + swimmer.frame_position();
                [x, x + b.length(0), b.origin[1], b.origin[1] + b.length(1)]
            })
            .collect()
    } else {
        Vec::new()
    };
    let levels = sim.hierarchy().levels();
    // The finest level's cells over the whole window, at most PICTURE_WIDTH across.
    let k = (0..levels)
        .rev()
        .find(|&k| g.n[0] << k <= PICTURE_WIDTH)
        .unwrap_or(0);
    let x0 = g.origin[0] + swimmer.frame_position();
    let vorticity: Vec<Vec<f64>> = (0..levels)
        .map(|l| {
            flow::sample::cell_vorticity(sim, l)
                .iter()
                .map(|w| w[2])
                .collect()
        })
        .collect();
    let mask: Vec<Vec<f64>> = (0..levels)
        .map(|l| flow::sample::body_mask(sim, l))
        .collect();
    // In 3D the layers of cells either side of the plane z = 0 (the window's middle).
    let layers = if D == 3 {
        let nz = g.n[D - 1] << k;
        (nz - 1) / 2..nz / 2 + 1
    } else {
        0..usize::MAX
    };
    let (n, vorticity) = flow::sample::composite(sim, &vorticity, k, 0.0, layers.clone());
    let (_, mask) = flow::sample::composite(sim, &mask, k, 0.0, layers);
    let (vorticity, mask) = if D == 3 {
        let n = [n[0], n[1], n[2]];
        (mid_plane(&vorticity, n), mid_plane(&mask, n))
    } else {
        (vorticity, mask)
    };
    Frame {
        nx: n[0],
        ny: n[1],
        vorticity,
        mask,
        extent: [x0, x0 + g.length(0), g.origin[1], g.origin[1] + g.length(1)],
        time: sim.time(),
        outlines,
    }
}

/// The most cells the vortex-core view samples the window on (about 200 MB of f64 fields).
const CORE_VIEW_CELLS: usize = 8 << 20;

/// The whole window of a 3D run sampled for the vortex-core view, on the finest level whose cells
/// over the window number at most [`CORE_VIEW_CELLS`]; `None` in 2D.
fn core_volume<const D: usize>(swimmer: &Swimmer<D>) -> Option<vortex_cores::Volume>
where
    Fish: flow::Body<D>,
{
    if D != 3 {
        return None;
    }
    let sim = swimmer.simulation();
    let g = sim.hierarchy().grid(0);
    let levels = sim.hierarchy().levels();
    let k = (0..levels)
        .rev()
        .find(|&k| g.cells() << (3 * k) <= CORE_VIEW_CELLS)
        .unwrap_or(0);
    let per_level =
        |f: &dyn Fn(usize) -> Vec<f64>| -> Vec<Vec<f64>> { (0..levels).map(f).collect() };
    let q = per_level(&|l| flow::sample::cell_q_criterion(sim, l));
    let mask = per_level(&|l| flow::sample::body_mask(sim, l));
    let wz = per_level(&|l| {
        flow::sample::cell_vorticity(sim, l)
            .iter()
            .map(|w| w[2])
            .collect()
    });
    let all = 0..usize::MAX;
    let (n, q) = flow::sample::composite(sim, &q, k, 0.0, all.clone());
    let (_, mask) = flow::sample::composite(sim, &mask, k, 0.0, all.clone());
    let (_, vorticity_z) = flow::sample::composite(sim, &wz, k, 0.0, all);
    let mut origin = [0.0; 3];
    origin[..D].copy_from_slice(&g.origin[..D]);
    origin[0] += swimmer.frame_position();
    Some(vortex_cores::Volume {
        n: std::array::from_fn(|a| if a < D { n[a] } else { 1 }),
        h: g.h / (1 << k) as f64,
        origin,
        q,
        mask,
        vorticity_z,
        time: sim.time(),
    })
}

/// The values on the middle plane of `n[2]` layers of cells (flat order, direction 0 fastest): the
/// middle layer, or the mean of the two middle ones when the plane lies between them.
fn mid_plane(values: &[f64], n: [usize; 3]) -> Vec<f64> {
    let layer = n[0] * n[1];
    let at = |k: usize| &values[k * layer..(k + 1) * layer];
    if n[2] % 2 == 1 {
        at(n[2] / 2).to_vec()
    } else {
        let (a, b) = (at(n[2] / 2 - 1), at(n[2] / 2));
        a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect()
    }
}

/// A frame as little-endian bytes: nx, ny (u64), time and extent (f64), vorticity (f32), mask (u8),
/// the number of outlines (u64) and each outline's four bounds (f64).
fn save_frame(path: &Path, f: &Frame) -> Result<()> {
    let mut b = Vec::with_capacity(64 + 5 * f.vorticity.len() + 32 * f.outlines.len());
    b.extend_from_slice(&(f.nx as u64).to_le_bytes());
    b.extend_from_slice(&(f.ny as u64).to_le_bytes());
    for v in std::iter::once(f.time).chain(f.extent) {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for v in &f.vorticity {
        b.extend_from_slice(&(*v as f32).to_le_bytes());
    }
    b.extend(
        f.mask
            .iter()
            .map(|m| (m.clamp(0.0, 1.0) * 255.0).round() as u8),
    );
    b.extend_from_slice(&(f.outlines.len() as u64).to_le_bytes());
    for v in f.outlines.iter().flatten() {
        b.extend_from_slice(&v.to_le_bytes());
    }
    Ok(write_atomic(path, &b)?)
}

fn load_frame(path: &Path) -> Result<Frame> {
    let b = std::fs::read(path)
        .map_err(|e| RunError::io(format!("{}: cannot read", path.display()), e))?;
    let u64_at =
        |i: usize| -> Option<u64> { Some(u64::from_le_bytes(b.get(i..i + 8)?.try_into().ok()?)) };
    let bad = || RunError::Data(format!("{}: not a whole frame", path.display()));
    let nx = u64_at(0).ok_or_else(bad)? as usize;
    let ny = u64_at(8).ok_or_else(bad)? as usize;
    let n = nx.checked_mul(ny).ok_or_else(bad)?;
    let tail = n
        .checked_mul(5)
        .and_then(|m| m.checked_add(56))
        .ok_or_else(bad)?;
    let boxes = u64_at(tail).ok_or_else(bad)? as usize;
    if Some(b.len()) != boxes.checked_mul(32).and_then(|m| m.checked_add(tail + 8)) {
        return Err(bad());
    }
    let f64_at = |i: usize| f64::from_bits(u64_at(i).unwrap_or(0));
    let vorticity = (0..n)
        .map(|k| {
            let i = 56 + 4 * k;
            f32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]) as f64
        })
        .collect();
    let mask = b[56 + 4 * n..tail]
        .iter()
        .map(|&m| m as f64 / 255.0)
        .collect();
    let outlines = (0..boxes)
        .map(|k| std::array::from_fn(|j| f64_at(tail + 8 + 32 * k + 8 * j)))
        .collect();
    Ok(Frame {
        nx,
        ny,
        vorticity,
        mask,
        extent: [f64_at(24), f64_at(32), f64_at(40), f64_at(48)],
        time: f64_at(16),
        outlines,
    })
}

/// Assembles the GIF from the saved frames, then removes them.
fn write_gif(dirs: &Dirs, frames: u64, limit: f64) -> Result<()> {
    if frames == 0 {
        return Ok(());
    }
    let first = load_frame(&dirs.frame(0))?;
    let mut gif = GifRecorder::new(&dirs.root.join("vorticity.gif"), first.nx, first.ny, 1, 40)?;
    for k in 0..frames {
        gif.push(&load_frame(&dirs.frame(k))?, limit)?;
    }
    gif.finish()?;
    std::fs::remove_dir_all(dirs.frames())
        .map_err(|e| RunError::io(format!("cannot remove {}", dirs.frames().display()), e))
}

/// Saves the flow fields and the run state (checkpoint), and the raw samples so far.
fn checkpoint<const D: usize>(
    dirs: &Dirs,
    hash: &str,
    swimmer: &Swimmer<D>,
    samples: &[Sample],
) -> Result<()>
where
    Fish: flow::Body<D>,
{
    write_atomic(&dirs.samples_raw(), raw_samples(samples).as_bytes())?;
    let sim = swimmer.simulation();
    let (u, p) = sim.packed_fields();
    let len = p.len();
    let mut fields: Vec<Vec<f64>> = u.to_vec();
    fields.push(p);
    let mut state = pack(&swimmer.state());
    if state.len() > len {
        return Err(RunError::Data(
            "the grid is too small to hold the run state in a checkpoint".into(),
        ));
    }
    state.resize(len, 0.0);
    fields.push(state);
    let step = sim.steps();
    let ckpt = Checkpoint {
        dimension: D as u32,
        case_hash: hash_bytes(hash),
        step,
        time: sim.time(),
        dt: sim.next_step(),
        fields,
    };
    Ok(write_atomic(
        &dirs.checkpoints().join(format!("step-{step:08}.ckpt")),
        &ckpt.encode(),
    )?)
}

/// The newest intact checkpoint of this case.
fn latest(dirs: &Dirs, hash: &str, monitor: &dyn Monitor) -> Result<Option<(PathBuf, Checkpoint)>> {
    let Ok(entries) = std::fs::read_dir(dirs.checkpoints()) else {
        return Ok(None);
    };
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ckpt"))
        .collect();
    found.sort();
    for path in found.into_iter().rev() {
        let bytes = std::fs::read(&path)
            .map_err(|e| RunError::io(format!("{}: cannot read", path.display()), e))?;
        match Checkpoint::decode(&bytes) {
            Ok(c) if c.case_hash == hash_bytes(hash) => return Ok(Some((path, c))),
            Ok(_) => {
                return Err(RunError::Refused(format!(
                    "{}: was written for a different case; refusing to resume",
                    path.display()
                )));
            }
            Err(e) => monitor.note(&format!("skipping {}: {e}", path.display())),
        }
    }
    Ok(None)
}

/// Number of values of a packed [`SwimState`] before its sample.
const STATE_HEAD: usize = 22;

/// The layout of a packed [`SwimState`], stored as its first value: a checkpoint of another layout
/// is refused rather than misread.
const STATE_LAYOUT: f64 = 4.0;

fn pack(s: &SwimState) -> Vec<f64> {
    let mut v = vec![
        STATE_LAYOUT,
        s.pose.centre[0],
        s.pose.centre[1],
        s.pose.heading,
        s.frame_position,
        s.frame_velocity,
    ];
    v.extend(s.velocity.iter().flatten());
    v.extend(s.angular);
    v.extend(s.steps);
    v.push(if s.free { 1.0 } else { 0.0 });
    v.extend([s.anchor.centre[0], s.anchor.centre[1], s.anchor.heading]);
    v.push(s.regrids as f64);
    debug_assert_eq!(v.len(), STATE_HEAD);
    v.extend(sample_values(&s.last));
    v
}

/// The run state and flow fields of a swimming checkpoint; the error says why it cannot be one.
fn unpack<const D: usize>(
    ckpt: Checkpoint,
) -> std::result::Result<(SwimState, FlowFields<D>), String> {
    let mut fields = ckpt.fields;
    if ckpt.dimension as usize != D || fields.len() != D + 2 {
        return Err(format!(
            "holds {} arrays of a {}D run, a {D}D swimming checkpoint has {}",
            fields.len(),
            ckpt.dimension,
            D + 2
        ));
    }
    let state = fields.pop().unwrap_or_default();
    let pressure = fields.pop().unwrap_or_default();
    let velocity: [Vec<f64>; D] = fields
        .try_into()
        .map_err(|_| "its velocity arrays are missing".to_string())?;
    if state.first() != Some(&STATE_LAYOUT) {
        return Err(
            "holds a run state of another layout (an older burstcoast wrote it); rerun without --resume"
                .into(),
        );
    }
    let last = sample_from(state.get(STATE_HEAD..).unwrap_or(&[]))
        .ok_or_else(|| "its run state is truncated".to_string())?;
    let s = &state;
    let st = SwimState {
        pose: Pose {
            centre: [s[1], s[2]],
            heading: s[3],
        },
        frame_position: s[4],
        frame_velocity: s[5],
        velocity: [[s[6], s[7]], [s[8], s[9]], [s[10], s[11]]],
        angular: [s[12], s[13], s[14]],
        steps: [s[15], s[16]],
        free: s[17] != 0.0,
        anchor: Pose {
            centre: [s[18], s[19]],
            heading: s[20],
        },
        regrids: s[21] as u64,
        last,
    };
    Ok((
        st,
        FlowFields {
            velocity,
            pressure,
            time: ckpt.time,
            steps: ckpt.step,
            dt: ckpt.dt,
        },
    ))
}

/// The raw sample columns, in order (SI; the units named are the 2D ones, per metre of depth: in
/// 3D forces are in N, powers in W, energies in J and the wetted size is an area in m²).
pub const RAW_COLUMNS: [&str; 29] = [
    "time_s",
    "x_m",
    "y_m",
    "heading_rad",
    "speed_m_s",
    "velocity_x_m_s",
    "velocity_y_m_s",
    "angular_velocity_rad_s",
    "pressure_thrust_N_m",
    "pressure_drag_N_m",
    "shear_thrust_N_m",
    "shear_drag_N_m",
    "force_x_N_m",
    "force_y_N_m",
    "hydro_power_W_m",
    "body_power_W_m",
    "body_energy_J_m",
    "energy_J_m",
    "distance_m",
    "wetted_m",
    "cycles_stage1",
    "cycles_stage2",
    "energy_balance_J_m",
    "unconverged_solves",
    "thrust_N_m",
    "drag_N_m",
    "held_force_N",
    "held_moment_x_Nm",
    "held_moment_y_Nm",
];

fn sample_values(s: &Sample) -> Vec<f64> {
    vec![
        s.time,
        s.position[0],
        s.position[1],
        s.heading,
        s.speed,
        s.velocity[0],
        s.velocity[1],
        s.angular_velocity,
        s.pressure_thrust,
        s.pressure_drag,
        s.shear_thrust,
        s.shear_drag,
        s.force[0],
        s.force[1],
        s.hydro_power,
        s.body_power,
        s.body_energy,
        s.energy,
        s.distance,
        s.wetted,
        s.cycles[0] as f64,
        s.cycles[1] as f64,
        s.energy_balance,
        s.unconverged as f64,
        s.thrust(),
        s.drag(),
        s.held_force,
        s.held_moment[0],
        s.held_moment[1],
    ]
}

fn sample_from(v: &[f64]) -> Option<Sample> {
    if v.len() < RAW_COLUMNS.len() {
        return None;
    }
    Some(Sample {
        time: v[0],
        position: [v[1], v[2]],
        heading: v[3],
        speed: v[4],
        velocity: [v[5], v[6]],
        angular_velocity: v[7],
        pressure_thrust: v[8],
        pressure_drag: v[9],
        shear_thrust: v[10],
        shear_drag: v[11],
        force: [v[12], v[13]],
        hydro_power: v[14],
        body_power: v[15],
        body_energy: v[16],
        energy: v[17],
        distance: v[18],
        wetted: v[19],
        cycles: [v[20] as usize, v[21] as usize],
        energy_balance: v[22],
        unconverged: v[23] as usize,
        held_force: v[26],
        held_moment: [v[27], v[28]],
    })
}

/// Raw samples as CSV with exact (round-trip) numbers, for resuming.
fn raw_samples(samples: &[Sample]) -> String {
    let mut out = RAW_COLUMNS.join(",") + "\n";
    for s in samples {
        let row: Vec<String> = sample_values(s).iter().map(|v| format!("{v:?}")).collect();
        out += &row.join(",");
        out.push('\n');
    }
    out
}

/// The first `step + 1` raw samples of a file written by [`raw_samples`].
fn read_samples(text: &str, step: u64) -> Result<Vec<Sample>> {
    let mut out = Vec::new();
    for (k, line) in text.lines().skip(1).enumerate() {
        if out.len() as u64 > step {
            break;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(str::parse)
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| RunError::Data(format!("samples line {}: {e}", k + 2)))?;
        out.push(
            sample_from(&v).ok_or_else(|| {
                RunError::Data(format!("samples line {}: too few columns", k + 2))
            })?,
        );
    }
    Ok(out)
}

/// File names inside the output directory.
struct Dirs {
    root: PathBuf,
}

impl Dirs {
    fn checkpoints(&self) -> PathBuf {
        self.root.join("checkpoints")
    }
    fn frames(&self) -> PathBuf {
        self.root.join("frames")
    }
    fn frame(&self, k: u64) -> PathBuf {
        self.frames().join(format!("frame-{k:06}.bin"))
    }
    fn pictures(&self) -> PathBuf {
        self.root.join("vorticity")
    }
    fn fields(&self) -> PathBuf {
        self.root.join("fields")
    }
    fn cores(&self) -> PathBuf {
        self.root.join("vortex-cores")
    }
    fn plots(&self) -> PathBuf {
        self.root.join("plots")
    }
    fn samples_raw(&self) -> PathBuf {
        self.checkpoints().join("samples-raw.csv")
    }
    fn holds_run(&self) -> bool {
        self.checkpoints().exists() || self.root.join("summary.json").exists()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_frame_loads_back_with_its_outlines_and_a_cut_one_is_refused() {
        let dir = std::env::temp_dir().join(format!("burstcoast-frame-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.bin");
        let mut f = Frame {
            nx: 3,
            ny: 2,
            vorticity: vec![-1.0, 0.0, 1.0, 2.0, -2.0, 0.5],
            mask: vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            extent: [0.0, 0.3, -0.1, 0.1],
            time: 0.25,
            outlines: vec![[0.05, 0.25, -0.05, 0.05], [0.1, 0.2, -0.02, 0.02]],
        };
        for boxes in [2, 0] {
            f.outlines.truncate(boxes);
            save_frame(&path, &f).unwrap();
            assert_eq!(load_frame(&path).unwrap(), f);
        }
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
        assert!(load_frame(&path).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
