//! A flow case run into an output folder: forces, fields, checkpoints and a summary (formats in
//! `docs/OUTPUTS.md`).

use crate::checkpoint::{Checkpoint, hash_bytes};
use crate::error::{Result, RunError};
use crate::forces_log::{ForcesLog, check_out_dir, coefficients};
use crate::monitor::Monitor;
use crate::{Outcome, RunOptions, StopReason};
use cases::flow_case::{Case, Problem};
use flow::forces::{ControlVolume, MomentumBalance, sum_elements, surface_elements};
use flow::{Simulation, sample};
use render::vtk::{self, CellArray, Image, Snapshot};
use render::write_atomic;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Runs the flow case `case` (already loaded from `case_path`) into `out`.
pub fn run(
    case: Case,
    case_path: &Path,
    out: &Path,
    options: &RunOptions,
    monitor: &dyn Monitor,
) -> Result<Outcome> {
    match case.dimension {
        2 => Runner::<2>::new(case, case_path, out, options, monitor)?
            .run(options.stop_after, monitor),
        3 => Runner::<3>::new(case, case_path, out, options, monitor)?
            .run(options.stop_after, monitor),
        d => Err(RunError::invalid(
            "dimension",
            format!("{d} is not allowed; expected 2 or 3"),
        )),
    }
}

/// Wall time between saves of the force log when no checkpoint falls due.
const FLUSH_EVERY: Duration = Duration::from_secs(10);

/// File names inside the output directory.
struct RunDir {
    root: PathBuf,
}

impl RunDir {
    fn forces(&self) -> PathBuf {
        self.root.join("forces.csv")
    }
    fn summary(&self) -> PathBuf {
        self.root.join("summary.json")
    }
    fn collection(&self) -> PathBuf {
        self.root.join("fields.pvd")
    }
    fn fields(&self) -> PathBuf {
        self.root.join("fields")
    }
    fn checkpoints(&self) -> PathBuf {
        self.root.join("checkpoints")
    }
    /// Snapshot path of level `l` relative to the root, for the collection: the base level (the
    /// whole grid) in `fields/`, a refined level in `fields/level-l/`.
    fn snapshot(step: u64, l: usize) -> String {
        if l == 0 {
            format!("fields/step-{step:08}.vti")
        } else {
            format!("fields/level-{l}/step-{step:08}.vti")
        }
    }
    fn checkpoint(&self, step: u64) -> PathBuf {
        self.checkpoints().join(format!("step-{step:08}.ckpt"))
    }
    /// Whether the directory already holds any output of a run.
    fn holds_run(&self) -> bool {
        [
            self.forces(),
            self.summary(),
            self.collection(),
            self.checkpoints(),
        ]
        .iter()
        .any(|p| p.exists())
    }
    /// Files of `dir` ending in `ext`, with the step in their `step-N.ext` name, newest first.
    fn numbered(dir: &Path, ext: &str) -> Vec<(u64, PathBuf)> {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Vec::new();
        };
        let mut found: Vec<(u64, PathBuf)> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter_map(|p| {
                let name = p.file_name()?.to_str()?;
                let step = name
                    .strip_prefix("step-")?
                    .strip_suffix(ext)?
                    .parse()
                    .ok()?;
                Some((step, p))
            })
            .collect();
        found.sort_by_key(|f| std::cmp::Reverse(f.0));
        found
    }
}

/// A run in progress.
struct Runner<const D: usize> {
    case: Case,
    case_path: PathBuf,
    hash: String,
    problem: Problem<D>,
    sim: Simulation<D>,
    dir: RunDir,
    log: ForcesLog,
    snapshots: Vec<Snapshot>,
    volumes: Vec<ControlVolume<D>>,
    balances: Vec<MomentumBalance<D>>,
    next_field: u64,
    resumed_from: Option<u64>,
    last_checkpoint: Option<PathBuf>,
}

impl<const D: usize> Runner<D> {
    /// Sets the run up: everything is checked, and a checkpoint restored, before anything is
    /// written.
    fn new(
        case: Case,
        case_path: &Path,
        out: &Path,
        options: &RunOptions,
        monitor: &dyn Monitor,
    ) -> Result<Self> {
        let in_case = |e: flow::FlowError| cases::CaseError::from(e).in_file(case_path);
        let problem = case.problem::<D>().map_err(in_case)?;
        let mut sim = problem.simulation().map_err(in_case)?;
        let dir = RunDir {
            root: out.to_path_buf(),
        };
        check_out_dir(&dir.root, dir.holds_run(), options.resume)?;
        let hash = case.hash();
        let mut log = ForcesLog::new(D, problem.bodies.len());
        let mut snapshots = Vec::new();
        let mut resumed_from = None;
        let mut last_checkpoint = None;
        if options.resume
            && let Some((path, ckpt)) = latest_checkpoint(&dir, &hash, D, monitor)?
        {
            let mut fields = ckpt.fields;
            let p = fields.pop().unwrap_or_default();
            let u: [Vec<f64>; D] = fields.try_into().map_err(|_| {
                RunError::Refused(format!(
                    "{}: holds the wrong number of fields",
                    path.display()
                ))
            })?;
            sim.restore(u, p, ckpt.time, ckpt.step, ckpt.dt)
                .map_err(|e| RunError::Refused(format!("{}: {e}", path.display())))?;
            let text = std::fs::read_to_string(dir.forces())
                .map_err(|e| RunError::io(format!("{}: cannot read", dir.forces().display()), e))?;
            log.load(&text, ckpt.step)?;
            if let Ok(text) = std::fs::read_to_string(dir.collection()) {
                snapshots = vtk::read_collection(&text);
                snapshots.retain(|s| s.step <= ckpt.step);
            }
            resumed_from = Some(ckpt.step);
            last_checkpoint = Some(path);
        }
        let volumes: Vec<ControlVolume<D>> = problem
            .bodies
            .iter()
            .map(|b| control_volume(&problem, sim.grid(), b))
            .collect();
        let balances = volumes.iter().map(|v| v.balance(&sim)).collect();
        let next_field = problem.field_interval.map_or(0, |i| {
            if resumed_from.is_some() {
                fields_due(sim.time(), i) + 1
            } else {
                0
            }
        });
        Ok(Self {
            case,
            case_path: case_path.to_path_buf(),
            hash,
            problem,
            sim,
            dir,
            log,
            snapshots,
            volumes,
            balances,
            next_field,
            resumed_from,
            last_checkpoint,
        })
    }

    /// Steps until the simulated time reaches the end time (or for `stop_after` steps), writing
    /// outputs as they fall due. The last step is not shortened to land on the end time: a step
    /// much shorter than its neighbours disturbs the pressure, and with it the forces.
    fn run(mut self, stop_after: Option<u64>, monitor: &dyn Monitor) -> Result<Outcome> {
        self.prepare_directory()?;
        let started = Instant::now();
        let first_step = self.sim.steps();
        let end = self.problem.end_time;
        let progress = monitor.progress("", self.sim.time(), end);
        let mut flushed = Instant::now();
        if self.resumed_from.is_none() {
            self.write_fields_if_due()?;
        }
        let stop_at = stop_after.map(|n| first_step + n);
        while self.sim.time() < end * (1.0 - 1e-12) {
            let reason = if stop_at == Some(self.sim.steps()) {
                Some(StopReason::StepLimit)
            } else if monitor.interrupted() {
                Some(StopReason::Interrupted)
            } else {
                None
            };
            if let Some(reason) = reason {
                progress.finish();
                self.save_log()?;
                return Ok(Outcome::Stopped {
                    steps: self.sim.steps() - first_step,
                    time: self.sim.time(),
                    reason,
                });
            }
            let stats = match self.sim.step() {
                Ok(s) => s,
                Err(e) => {
                    progress.finish();
                    self.save_log()?;
                    let kept = self
                        .last_checkpoint
                        .as_ref()
                        .map_or("no checkpoint was written".to_string(), |p| {
                            format!("last good checkpoint: {}", p.display())
                        });
                    return Err(RunError::Failed {
                        error: Box::new(e.into()),
                        kept,
                    });
                }
            };
            self.record(stats);
            self.warn_if_unconverged(stats, monitor);
            self.write_fields_if_due()?;
            let step = self.sim.steps();
            if self
                .problem
                .checkpoint_interval
                .is_some_and(|k| step % k == 0)
            {
                self.save_checkpoint()?;
                flushed = Instant::now();
            } else if flushed.elapsed() > FLUSH_EVERY {
                self.save_log()?;
                flushed = Instant::now();
            }
            progress.update(step, self.sim.time(), stats.dt);
        }
        progress.finish();
        if self.problem.checkpoint_interval.is_some() {
            self.save_checkpoint()?;
        } else {
            self.save_log()?;
        }
        let wall = started.elapsed().as_secs_f64();
        let steps = self.sim.steps() - first_step;
        let summary = self.write_summary(wall, steps)?;
        Ok(Outcome::Flow {
            steps,
            time: self.sim.time(),
            wall,
            out: self.dir.root.clone(),
            summary,
        })
    }

    /// Creates the output folders, copies the case, and on a resume removes snapshots newer than
    /// the state resumed from.
    fn prepare_directory(&self) -> Result<()> {
        for d in [&self.dir.root, &self.dir.fields(), &self.dir.checkpoints()] {
            std::fs::create_dir_all(d)
                .map_err(|e| RunError::io(format!("{}: cannot create", d.display()), e))?;
        }
        let text = std::fs::read(&self.case_path)
            .map_err(|e| RunError::io(format!("{}: cannot read", self.case_path.display()), e))?;
        write_atomic(&self.dir.root.join("case.toml"), &text)?;
        let from = self.sim.steps();
        for (step, path) in RunDir::numbered(&self.dir.fields(), ".vti") {
            if step > from || self.resumed_from.is_none() {
                std::fs::remove_file(&path)
                    .map_err(|e| RunError::io(format!("{}: cannot remove", path.display()), e))?;
            }
        }
        Ok(())
    }

    /// Appends the force-log row of the step just taken.
    fn record(&mut self, stats: flow::StepStats) {
        let sim = &self.sim;
        let t = sim.time();
        let mut row = vec![sim.steps() as f64, t, stats.dt];
        for s in &stats.pressure {
            row.push(s.cycles as f64);
            row.push(s.residual);
        }
        row.push(stats.unconverged() as f64);
        for (k, ball) in self.problem.bodies.iter().enumerate() {
            let elements = surface_elements(sim, k);
            let f = sum_elements(&elements, ball.centre_at(t));
            let now = self.volumes[k].balance(sim);
            let before = &self.balances[k];
            let total = f.total();
            row.extend_from_slice(&f.pressure);
            row.extend_from_slice(&f.viscous);
            row.extend_from_slice(&total);
            for a in 0..D {
                let dm = (now.momentum[a] - before.momentum[a]) / stats.dt;
                row.push(-dm - 0.5 * (now.flux[a] + before.flux[a]));
            }
            if D == 2 {
                row.push(f.moment[2]);
            } else {
                row.extend_from_slice(&f.moment);
            }
            self.balances[k] = now;
        }
        self.log.push(row);
    }

    /// Tells the monitor when a step went on with an unconverged pressure (allowed by
    /// `numerics.pressure_unconverged = "warn"`): at the first such step and then at every
    /// thousandth, with the count so far (every step's count is in `forces.csv`).
    fn warn_if_unconverged(&self, stats: flow::StepStats, monitor: &dyn Monitor) {
        if stats.unconverged() == 0 {
            return;
        }
        let total = unconverged_total(&self.log);
        if total == stats.unconverged() as u64 || total % 1000 < stats.unconverged() as u64 {
            monitor.note(&format!(
                "warning: step {} went on with {} unconverged pressure solve(s) ({total} so far; see unconverged_solves in forces.csv)",
                self.sim.steps(),
                stats.unconverged()
            ));
        }
    }

    /// Writes a snapshot and the collection when the simulated time has passed the next multiple
    /// of the field interval.
    fn write_fields_if_due(&mut self) -> Result<()> {
        let Some(interval) = self.problem.field_interval else {
            return Ok(());
        };
        let due = fields_due(self.sim.time(), interval);
        if due < self.next_field {
            return Ok(());
        }
        self.next_field = due + 1;
        let step = self.sim.steps();
        for (part, bytes) in snapshot(&self.sim).iter().enumerate() {
            let file = RunDir::snapshot(step, part);
            write_atomic(&self.dir.root.join(&file), bytes)?;
            self.snapshots.push(Snapshot {
                step,
                time: self.sim.time(),
                part,
                file,
            });
        }
        Ok(write_atomic(
            &self.dir.collection(),
            vtk::collection(&self.snapshots).as_bytes(),
        )?)
    }

    /// Writes the force log.
    fn save_log(&self) -> Result<()> {
        Ok(write_atomic(
            &self.dir.forces(),
            self.log.text().as_bytes(),
        )?)
    }

    /// Writes the force log, then a checkpoint of the current step, and keeps the newest two.
    fn save_checkpoint(&mut self) -> Result<()> {
        self.save_log()?;
        let sim = &self.sim;
        let (u, p) = sim.packed_fields();
        let mut fields: Vec<Vec<f64>> = u.to_vec();
        fields.push(p);
        let ckpt = Checkpoint {
            dimension: D as u32,
            case_hash: hash_bytes(&self.hash),
            step: sim.steps(),
            time: sim.time(),
            dt: sim.next_step(),
            fields,
        };
        let path = self.dir.checkpoint(ckpt.step);
        write_atomic(&path, &ckpt.encode())?;
        for (_, old) in RunDir::numbered(&self.dir.checkpoints(), ".ckpt")
            .iter()
            .skip(2)
        {
            std::fs::remove_file(old)
                .map_err(|e| RunError::io(format!("{}: cannot remove", old.display()), e))?;
        }
        self.last_checkpoint = Some(path);
        Ok(())
    }

    /// Writes `summary.json`.
    fn write_summary(&self, wall: f64, steps: u64) -> Result<serde_json::Value> {
        let g = &self.problem.grid;
        let s = &self.problem.settings;
        let force_unit = if D == 2 { "N/m (per unit depth)" } else { "N" };
        let moment_unit = if D == 2 {
            "N·m/m (per unit depth)"
        } else {
            "N·m"
        };
        let reference = self.problem.reference;
        let bodies: Vec<_> = self
            .case
            .bodies
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let coeffs = reference.map(|r| {
                    let scale = 0.5 * s.density * r.velocity_m_per_s.powi(2) * r.area;
                    coefficients(&self.log, D, k, r.average_from_s, scale)
                });
                json!({
                    "index": k,
                    "shape": b.shape,
                    "centre_m": b.centre,
                    "radius_m": b.radius,
                    "force_coefficients": coeffs,
                })
            })
            .collect();
        let cycles_max = self
            .log
            .rows()
            .iter()
            .flat_map(|r| [r[3], r[5]])
            .fold(0.0, f64::max);
        let hierarchy = self.sim.hierarchy();
        let cells = hierarchy.cells();
        let levels: Vec<_> = (1..hierarchy.levels())
            .map(|l| {
                let lg = hierarchy.grid(l);
                json!({
                    "level": l,
                    "cells": lg.n.to_vec(),
                    "cell_size_m": lg.h,
                    "origin_m": lg.origin.to_vec(),
                    "extent_m": (0..D).map(|d| lg.length(d)).collect::<Vec<_>>(),
                })
            })
            .collect();
        let summary = json!({
            "case": self.case_path.display().to_string(),
            "case_hash": self.hash,
            "dimension": D,
            "grid": {
                "cells": g.n.to_vec(),
                "cell_size_m": g.h,
                "origin_m": g.origin.to_vec(),
                "extent_m": (0..D).map(|d| g.length(d)).collect::<Vec<_>>(),
                "multigrid_levels": self.sim.multigrid_levels(),
            },
            "refined_levels": levels,
            "cells": cells,
            "steps": self.sim.steps(),
            "steps_this_invocation": steps,
            "resumed_from_step": self.resumed_from,
            "simulated_time_s": self.sim.time(),
            "end_time_s": self.problem.end_time,
            "wall_time_s": wall,
            "ns_per_cell_step": if steps > 0 { wall * 1e9 / (cells as f64 * steps as f64) } else { 0.0 },
            "pressure_cycles_max": cycles_max,
            "pressure_unconverged_solves": unconverged_total(&self.log),
            "fluid": {
                "density_kg_per_m3": s.density,
                "kinematic_viscosity_m2_per_s": s.nu,
            },
            "numerics": {
                "cfl": s.cfl,
                "viscous_limit": s.viscous_limit,
                "dt_max_s": s.dt_max,
                "pressure_tolerance": s.pressure_tolerance,
                "kernel_width_cells": s.kernel_width,
                "velocity_scale_m_per_s": s.velocity_scale,
                "pressure_unconverged": cases::flow_case::unconverged_name(s.on_unconverged),
            },
            "reference": reference.map(|r| json!({
                "velocity_m_per_s": r.velocity_m_per_s,
                "length_m": r.length_m,
                "area": r.area,
                "area_unit": if D == 2 { "m (per unit depth)" } else { "m²" },
                "reynolds_number": r.reynolds_number,
                "average_from_s": r.average_from_s,
                "force_scale": 0.5 * s.density * r.velocity_m_per_s.powi(2) * r.area,
                "time_scale_s": r.length_m / r.velocity_m_per_s,
                "coefficient": "C = F / (½ ρ U² A) over rows with time ≥ average_from_s",
            })),
            "bodies": bodies,
            "files": {
                "forces": "forces.csv",
                "fields": if self.problem.field_interval.is_some() { Some("fields.pvd") } else { None },
                "snapshots": self.snapshots.len(),
                "checkpoint": self.last_checkpoint.as_ref().map(|p| {
                    p.strip_prefix(&self.dir.root).unwrap_or(p).display().to_string()
                }),
            },
            "units": {
                "time": "s",
                "length": "m",
                "velocity": "m/s",
                "pressure": "Pa",
                "vorticity": "1/s",
                "force": force_unit,
                "moment": moment_unit,
                "pressure_residual": "m²/s² (kinematic pressure, integrated Poisson form)",
                "body_mask": "1 (1 − μ₀: 1 inside a body, 0 in the fluid)",
                "q_criterion": "1/s² (½(‖Ω‖² − ‖S‖²), positive in vortex cores)",
            },
        });
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| RunError::Data(format!("summary.json: {e}")))?;
        write_atomic(&self.dir.summary(), text.as_bytes())?;
        Ok(summary)
    }
}

/// Pressure solves that stopped above their tolerance over the whole log.
fn unconverged_total(log: &ForcesLog) -> u64 {
    let col = log.column("unconverged_solves");
    log.rows()
        .iter()
        .filter_map(|r| col.map(|c| r[c] as u64))
        .sum()
}

/// The number of whole field intervals up to time `t` (with a relative tolerance of 1e-9).
fn fields_due(t: f64, interval: f64) -> u64 {
    ((t + 1e-9 * interval) / interval).floor() as u64
}

/// The momentum-balance box of a body on the bodies' grid `g` (the finest level): the region it
/// sweeps until the end time, widened by its radius and the kernel band plus two cells on every
/// side, clipped to that grid.
fn control_volume<const D: usize>(
    problem: &Problem<D>,
    g: &flow::Grid<D>,
    ball: &flow::Ball<D>,
) -> ControlVolume<D> {
    let margin = ball.radius + problem.settings.kernel_width * g.h + 2.0 * g.h;
    let (mut lo, mut hi) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
    for k in 0..=100 {
        let c = ball.centre_at(problem.end_time * k as f64 / 100.0);
        for d in 0..D {
            lo[d] = lo[d].min(c[d] - ball.radius - margin);
            hi[d] = hi[d].max(c[d] + ball.radius + margin);
        }
    }
    ControlVolume::around(g, lo, hi)
}

/// The `.vti` bytes of the current flow, one image per level (base first): velocity, pressure,
/// vorticity, body mask and the Q-criterion at cell centres, and on a level with a finer one above
/// it the cells that one covers.
pub(crate) fn snapshot<const D: usize>(sim: &Simulation<D>) -> Vec<Vec<u8>> {
    let levels = sim.hierarchy().levels();
    (0..levels).map(|l| level_snapshot(sim, l)).collect()
}

/// The `.vti` bytes of level `l`.
fn level_snapshot<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<u8> {
    let g = sim.hierarchy().grid(l);
    let image = Image {
        cells: std::array::from_fn(|d| if d < D { g.n[d] } else { 1 }),
        origin: std::array::from_fn(|d| if d < D { g.origin[d] } else { 0.0 }),
        spacing: g.h,
    };
    let velocity = sample::cell_velocity(sim, l)
        .iter()
        .flat_map(|v| std::array::from_fn::<f64, 3, _>(|a| if a < D { v[a] } else { 0.0 }))
        .collect();
    let vorticity = sample::cell_vorticity(sim, l);
    let vorticity = if D == 2 {
        vorticity.iter().map(|w| w[2]).collect()
    } else {
        vorticity.iter().flatten().copied().collect()
    };
    let mut arrays = vec![
        CellArray {
            name: "velocity",
            components: 3,
            values: velocity,
        },
        CellArray {
            name: "pressure",
            components: 1,
            values: sample::cell_pressure(sim, l),
        },
        CellArray {
            name: "vorticity",
            components: if D == 2 { 1 } else { 3 },
            values: vorticity,
        },
        CellArray {
            name: "body_mask",
            components: 1,
            values: sample::body_mask(sim, l),
        },
        CellArray {
            name: "q_criterion",
            components: 1,
            values: sample::cell_q_criterion(sim, l),
        },
    ];
    let mut units =
        "time s, length m, velocity m/s, pressure Pa, vorticity 1/s, body_mask 1 (1 - mu0), q_criterion 1/s^2"
            .to_string();
    if l + 1 < sim.hierarchy().levels() {
        arrays.push(CellArray {
            name: "refined",
            components: 1,
            values: sample::covered(sim, l),
        });
        units.push_str(", refined 1 (1 where the next level holds the cell)");
    }
    vtk::image_data(&image, sim.time(), &units, &arrays)
}

/// The newest checkpoint in `dir` that reads back intact; damaged ones are reported and skipped,
/// one of another case is refused.
fn latest_checkpoint(
    dir: &RunDir,
    hash: &str,
    dimension: usize,
    monitor: &dyn Monitor,
) -> Result<Option<(PathBuf, Checkpoint)>> {
    for (_, path) in RunDir::numbered(&dir.checkpoints(), ".ckpt") {
        let bytes = std::fs::read(&path)
            .map_err(|e| RunError::io(format!("{}: cannot read", path.display()), e))?;
        let ckpt = match Checkpoint::decode(&bytes) {
            Ok(c) => c,
            Err(e) => {
                monitor.note(&format!("skipping {}: {e}", path.display()));
                continue;
            }
        };
        if ckpt.case_hash != hash_bytes(hash) || ckpt.dimension as usize != dimension {
            return Err(RunError::Refused(format!(
                "{}: was written for a different case (its grid, fluid, boundaries, bodies or initial condition differ); refusing to resume",
                path.display()
            )));
        }
        return Ok(Some((path, ckpt)));
    }
    Ok(None)
}
