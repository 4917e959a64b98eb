//! SLURM job arrays (one entry per task, over the same folder and resume rules as a build) and merges
//! of database folders of one sweep (e.g. partial builds on several machines).

use std::path::{Path, PathBuf};

use crate::error::{DatabaseError, IoContext as _, Result};
use crate::layout::{
    CASES, SWEEP_FILE, State, check_done, entry_dir, folder_sweep, state, write_sweep_copy,
};
use cases::sweep::{Entry, Sweep};
use render::write_atomic;

/// A SLURM job array for a database folder.
#[derive(Clone, Debug)]
pub struct JobsOptions<'a> {
    /// The sweep file.
    pub sweep: &'a Path,
    /// Database folder the jobs build into (on a file system every node sees); the scripts go in
    /// `DIR/slurm/`.
    pub out: &'a Path,
    /// Wall-time limit of each array task, SLURM format (e.g. `02:00:00`).
    pub time: &'a str,
    /// Cores per array task.
    pub cpus: usize,
    /// The burstcoast executable as the nodes should call it.
    pub program: &'a str,
}

/// What [`jobs`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct JobScripts {
    /// The `slurm/` folder of the database.
    pub folder: PathBuf,
    /// Array tasks (every entry but the coast).
    pub tasks: usize,
    /// The script that submits the array and the finishing job.
    pub submit: PathBuf,
}

/// What [`merge`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    /// Entries copied into the merged folder.
    pub copied: usize,
    /// Entries still missing, by name.
    pub missing: Vec<String>,
    /// The assembled database's summary once no entry is missing.
    pub assembled: Option<serde_json::Value>,
}

/// Quotes a path for a POSIX shell.
fn quoted(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// Writes a SLURM job array that builds the database of `args.sweep` into `args.out`.
pub fn jobs(args: &JobsOptions) -> Result<JobScripts> {
    let (sweep, text) = Sweep::read(args.sweep)?;
    if args.cpus == 0 {
        return Err(DatabaseError::Refused(
            "--cpus: 0 is not allowed; expected at least 1 core per task".into(),
        ));
    }
    if args.out.join(SWEEP_FILE).exists() {
        let theirs = folder_sweep(args.out)?;
        if theirs.hash()? != sweep.hash()? {
            return Err(DatabaseError::Refused(format!(
                "--out {}: was started by a different sweep; choose another directory",
                args.out.display()
            )));
        }
    } else {
        std::fs::create_dir_all(args.out.join(CASES))
            .context(|| format!("cannot create {}", args.out.display()))?;
        write_sweep_copy(args.out, &sweep, &text)?;
    }
    let slurm = args.out.join("slurm");
    std::fs::create_dir_all(&slurm).context(|| format!("cannot create {}", slurm.display()))?;
    let entries: Vec<String> = sweep
        .entries()
        .into_iter()
        .filter(|e| *e != Entry::Coast)
        .map(|e| e.name())
        .collect();
    write_atomic(
        &slurm.join("entries.txt"),
        (entries.join("\n") + "\n").as_bytes(),
    )?;
    let dir = std::path::absolute(args.out)
        .context(|| format!("{}: cannot resolve", args.out.display()))?;
    let sweep_copy = dir.join(SWEEP_FILE);
    let program = args.program;
    let array = format!(
        "#!/bin/bash\n\
         # One database entry (burst or tow) per array task; rerunning a task resumes or skips its entry.\n\
         #SBATCH --job-name={name}-entries\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={logs}/entry-%a.log\n\
         set -euo pipefail\n\
         entry=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {list})\n\
         exec {program} database build {sweep} --out {dir} --jobs 1 --case \"$entry\"\n",
        name = sweep.database.name,
        last = entries.len() - 1,
        cpus = args.cpus,
        time = args.time,
        logs = quoted(&slurm),
        list = quoted(&slurm.join("entries.txt")),
        sweep = quoted(&sweep_copy),
        dir = quoted(&dir),
    );
    let finish = format!(
        "#!/bin/bash\n\
         # After the array: the coast (it starts above the fastest burst), then the database is assembled.\n\
         #SBATCH --job-name={name}-finish\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={logs}/finish.log\n\
         set -euo pipefail\n\
         exec {program} database build {sweep} --out {dir} --jobs 1\n",
        name = sweep.database.name,
        cpus = args.cpus,
        time = args.time,
        logs = quoted(&slurm),
        sweep = quoted(&sweep_copy),
        dir = quoted(&dir),
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the entry array, then the coast and assembly once every array task has ended.\n\
         set -euo pipefail\n\
         cd {slurm}\n\
         array=$(sbatch --parsable entries.sbatch)\n\
         sbatch --dependency=afterany:\"${{array%%;*}}\" finish.sbatch\n",
        slurm = quoted(&slurm),
    );
    for (file, body) in [
        ("entries.sbatch", array),
        ("finish.sbatch", finish),
        ("submit.sh", submit),
    ] {
        write_atomic(&slurm.join(file), body.as_bytes())?;
    }
    Ok(JobScripts {
        submit: slurm.join("submit.sh"),
        folder: slurm,
        tasks: entries.len(),
    })
}

/// Copies folder `from` to `to` (files and sub-folders).
fn copy_tree(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to).context(|| format!("cannot create {}", to.display()))?;
    for item in std::fs::read_dir(from).context(|| format!("cannot read {}", from.display()))? {
        let item = item.context(|| format!("cannot read {}", from.display()))?;
        let target = to.join(item.file_name());
        let kind = item
            .file_type()
            .context(|| format!("cannot read {}", item.path().display()))?;
        if kind.is_dir() {
            copy_tree(&item.path(), &target)?;
        } else {
            std::fs::copy(item.path(), &target).context(|| {
                format!(
                    "cannot copy {} to {}",
                    item.path().display(),
                    target.display()
                )
            })?;
        }
    }
    Ok(())
}

/// Joins the database folders `dirs` into `out`: every finished entry whose case is the one the
/// sweep asks for (the sweep `sweep`, or else the first folder's, which every folder must then hold).
pub fn merge(dirs: &[PathBuf], sweep: Option<&Path>, out: &Path) -> Result<Merged> {
    let Some(first) = dirs.first() else {
        return Err(DatabaseError::Refused(
            "database merge: no folders to merge".into(),
        ));
    };
    let (sweep, text) = match sweep {
        Some(path) => Sweep::read(path)?,
        None => {
            let path = first.join(SWEEP_FILE);
            let sweep = folder_sweep(first)?;
            let hash = sweep.hash()?;
            for d in &dirs[1..] {
                if folder_sweep(d)?.hash()? != hash {
                    return Err(DatabaseError::Refused(format!(
                        "{}: was built from a different sweep than {}; pass --sweep to merge the entries \
                         a given sweep needs",
                        d.display(),
                        first.display()
                    )));
                }
            }
            let text = std::fs::read_to_string(&path)
                .context(|| format!("{}: cannot read", path.display()))?;
            (sweep, text)
        }
    };
    let hash = sweep.hash()?;
    if out.join(SWEEP_FILE).exists() {
        if folder_sweep(out)?.hash()? != hash {
            return Err(DatabaseError::Refused(format!(
                "--out {}: holds a different sweep; choose another directory",
                out.display()
            )));
        }
    } else {
        let holds_files = out.exists()
            && std::fs::read_dir(out)
                .context(|| format!("cannot read {}", out.display()))?
                .next()
                .is_some();
        if holds_files {
            return Err(DatabaseError::Refused(format!(
                "--out {}: exists, is not empty and holds no database; choose another directory",
                out.display()
            )));
        }
        std::fs::create_dir_all(out.join(CASES))
            .context(|| format!("cannot create {}", out.display()))?;
        write_sweep_copy(out, &sweep, &text)?;
    }
    let (mut taken, mut missing) = (0usize, Vec::new());
    for e in sweep.entries() {
        let target = entry_dir(out, e);
        let expected = match e {
            Entry::Coast => match crate::layout::coast_case(&sweep, out) {
                Ok(c) => c.hash(),
                Err(_) => {
                    missing.push(e.name());
                    continue;
                }
            },
            _ => sweep.case(e).hash(),
        };
        if matches!(state(&target, Some(&expected)), State::Done(_))
            && crate::series::complete(&target, e, &sweep)?
        {
            continue;
        }
        // A source must hold its series, or the samples to derive it from.
        let readable = |d: &PathBuf| {
            check_done(d).is_ok_and(|done| {
                done.case_hash == expected
                    && (done.series_sha256.is_some()
                        || !crate::series::has_series(e)
                        || d.join("samples.csv").exists())
            })
        };
        let mut sources = dirs.iter().map(|d| entry_dir(d, e)).filter(readable);
        let Some(source) = sources.next() else {
            missing.push(e.name());
            continue;
        };
        let done = check_done(&source)
            .map_err(|why| DatabaseError::Data(format!("{}: {why}", source.display())))?;
        for other in sources {
            if let Ok(o) = check_done(&other)
                && (o.case_hash != done.case_hash || o.samples_sha256 != done.samples_sha256)
            {
                return Err(DatabaseError::Refused(format!(
                    "entry {}: {} and {} hold different results; remove one before merging",
                    e.name(),
                    source.display(),
                    other.display()
                )));
            }
        }
        let staging = out.join(CASES).join(format!(".{}.merge", e.name()));
        let _ = std::fs::remove_dir_all(&staging);
        copy_tree(&source, &staging)?;
        let _ = std::fs::remove_file(staging.join("running.json"));
        if target.exists() {
            std::fs::remove_dir_all(&target)
                .context(|| format!("cannot remove {}", target.display()))?;
        }
        std::fs::rename(&staging, &target)
            .context(|| format!("cannot move {} into place", staging.display()))?;
        if !crate::series::complete(&target, e, &sweep)? {
            return Err(DatabaseError::Data(format!(
                "{}: copied without the samples its series comes from",
                target.display()
            )));
        }
        taken += 1;
    }
    let assembled = if missing.is_empty() {
        Some(crate::assemble::assemble(&sweep, out)?)
    } else {
        None
    };
    Ok(Merged {
        copied: taken,
        missing,
        assembled,
    })
}
