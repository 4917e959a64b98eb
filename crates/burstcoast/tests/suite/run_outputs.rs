//! `burstcoast run` end to end on tiny cases: a stopped and resumed run matches an unbroken one
//! bit for bit, and the VTK files read back (here by a small parser, and by the `vtk` package
//! from PyPI through `tests/read_vtk.py` where it is installed).

use crate::common;
use common::{CHANNEL, run_ok, scratch, write_case};
use std::path::{Path, PathBuf};

#[test]
fn a_stopped_run_resumed_ends_with_the_same_forces_as_an_unbroken_one() {
    let dir = scratch("resume");
    let case = write_case(&dir, CHANNEL);
    let whole = dir.join("whole");
    run_ok(&case, &whole, &[]);
    let broken = dir.join("broken");
    // Stop at step 25: the last checkpoint is step 20, so forces.csv holds five rows to drop.
    run_ok(&case, &broken, &["--stop-after", "25"]);
    let partial = std::fs::read_to_string(broken.join("forces.csv")).unwrap();
    assert_eq!(partial.lines().count(), 1 + 25);
    assert!(!broken.join("summary.json").exists());
    run_ok(&case, &broken, &["--resume", "--stop-after", "12"]);
    run_ok(&case, &broken, &["--resume"]);
    let a = std::fs::read_to_string(whole.join("forces.csv")).unwrap();
    let b = std::fs::read_to_string(broken.join("forces.csv")).unwrap();
    assert!(a.lines().count() > 40, "too few steps to test anything");
    assert_eq!(a, b, "resumed forces differ from the unbroken run");
    for file in ["fields.pvd", "fields/step-00000000.vti"] {
        assert_eq!(
            std::fs::read(whole.join(file)).unwrap(),
            std::fs::read(broken.join(file)).unwrap(),
            "{file}"
        );
    }
    let last = newest(&whole.join("fields"));
    let name = last.file_name().unwrap();
    assert_eq!(
        std::fs::read(&last).unwrap(),
        std::fs::read(broken.join("fields").join(name)).unwrap()
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(broken.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["resumed_from_step"], 30);
    let cd = summary["bodies"][0]["force_coefficients"]["surface"][0]["mean"]
        .as_f64()
        .unwrap();
    assert!(cd.is_finite() && cd > 0.0, "mean drag coefficient {cd}");
}

#[test]
fn a_damaged_checkpoint_is_skipped_for_the_one_before_it() {
    let dir = scratch("damaged");
    let case = write_case(&dir, &CHANNEL.replace("end_time = 2.0", "end_time = 0.8"));
    let out = dir.join("out");
    run_ok(&case, &out, &[]);
    let whole = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let newest = newest(&out.join("checkpoints"));
    let mut bytes = std::fs::read(&newest).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x40;
    std::fs::write(&newest, bytes).unwrap();
    let o = common::run(&case, &out, &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(
        said.contains("skipping") && said.contains("checksum"),
        "{said}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("forces.csv")).unwrap(),
        whole
    );
}

#[test]
fn a_refined_run_writes_each_level_resumes_bit_for_bit_and_ignores_the_thread_count() {
    let dir = scratch("refined");
    let text = CHANNEL.replace("end_time = 2.0", "end_time = 1.0")
        + "[refinement]\nlevels = 1\nband = 4\n";
    let case = write_case(&dir, &text);
    let run_on = |threads: &str, out: &std::path::Path, extra: &[&str]| {
        common::run_ok_on(threads, &case, out, extra)
    };
    let (one, two, broken) = (dir.join("one"), dir.join("two"), dir.join("broken"));
    run_on("1", &one, &[]);
    run_on("2", &two, &[]);
    run_on("2", &broken, &["--stop-after", "25"]);
    run_on("1", &broken, &["--resume"]);
    let forces = |d: &Path| std::fs::read_to_string(d.join("forces.csv")).unwrap();
    assert!(
        forces(&one).lines().count() > 40,
        "too few steps to test anything"
    );
    assert_eq!(
        forces(&one),
        forces(&two),
        "forces depend on the thread count"
    );
    assert_eq!(forces(&one), forces(&broken), "resumed forces differ");
    // One image per level at every snapshot, listed as parts 0 and 1 of the collection.
    let pvd = std::fs::read_to_string(one.join("fields.pvd")).unwrap();
    let files: Vec<&str> = pvd
        .lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|l| attr(l, "file"))
        .collect();
    let fine: Vec<&&str> = files
        .iter()
        .filter(|f| f.starts_with("fields/level-1/"))
        .collect();
    assert!(!fine.is_empty() && 2 * fine.len() == files.len(), "{pvd}");
    for f in &files {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(broken.join(f)).unwrap(),
            "{f}"
        );
    }
    let base = Vti::read(&one.join(files[0]));
    let top = Vti::read(&one.join(fine[0]));
    let spacing = |v: &Vti| -> f64 {
        let line = v.header.lines().find(|l| l.contains("<ImageData")).unwrap();
        attr(line, "Spacing")
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(spacing(&top), 0.5 * spacing(&base));
    // The base level marks the cells the refined level holds: the body's bounds and the band.
    let (_, refined) = base.array("refined");
    let held = refined.iter().filter(|&&r| r == 1.0).count();
    let (_, mask) = top.array("body_mask");
    assert!(
        held > 0 && 4 * held == mask.len(),
        "{held} of {}",
        refined.len()
    );
    assert!(
        mask.iter().any(|&m| m > 0.99),
        "the body is on the refined level"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(one.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["refined_levels"][0]["cell_size_m"], 0.005);
    assert_eq!(summary["cells"], 512 + mask.len());
    read_back_with_python_vtk(&one);
}

/// The file with the highest step in `dir`.
fn newest(dir: &Path) -> PathBuf {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files.pop().unwrap()
}

/// The value of attribute `name` in the XML text `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let start = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    let len = tag[start..].find('"').unwrap();
    &tag[start..start + len]
}

/// A `.vti` read back: the XML header and each appended array by name.
struct Vti {
    header: String,
    arrays: Vec<(String, usize, Vec<f64>)>,
}

impl Vti {
    fn read(path: &Path) -> Self {
        let bytes = std::fs::read(path).unwrap();
        let marker = b"<AppendedData encoding=\"raw\">\n_";
        let at = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap();
        let header = String::from_utf8(bytes[..at].to_vec()).unwrap();
        let data = &bytes[at + marker.len()..];
        assert!(
            header.contains("header_type=\"UInt64\"")
                && header.contains("byte_order=\"LittleEndian\"")
        );
        let arrays = header
            .lines()
            .filter(|l| l.trim_start().starts_with("<DataArray"))
            .map(|l| {
                let offset: usize = attr(l, "offset").parse().unwrap();
                let len = u64::from_le_bytes(data[offset..offset + 8].try_into().unwrap()) as usize;
                let values = data[offset + 8..offset + 8 + len]
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect();
                let components = if l.contains("NumberOfComponents") {
                    attr(l, "NumberOfComponents").parse().unwrap()
                } else {
                    1
                };
                (attr(l, "Name").to_string(), components, values)
            })
            .collect();
        Self { header, arrays }
    }

    fn array(&self, name: &str) -> (usize, &[f64]) {
        let a = self
            .arrays
            .iter()
            .find(|a| a.0 == name)
            .unwrap_or_else(|| panic!("no array {name}"));
        (a.1, &a.2)
    }
}

#[test]
fn the_vti_header_and_appended_data_read_back() {
    let dir = scratch("vti");
    let case = write_case(&dir, &CHANNEL.replace("end_time = 2.0", "end_time = 0.5"));
    let out = dir.join("out");
    run_ok(&case, &out, &[]);
    let vti = Vti::read(&out.join("fields/step-00000000.vti"));
    assert!(
        vti.header.contains("WholeExtent=\"0 32 0 16 0 0\""),
        "{}",
        vti.header
    );
    assert!(vti.header.contains("Spacing=\"1e-2 1e-2 1e-2\""));
    assert!(
        vti.header
            .contains("units: time s, length m, velocity m/s, pressure Pa")
    );
    let cells = 32 * 16;
    let (c, velocity) = vti.array("velocity");
    assert_eq!((c, velocity.len()), (3, 3 * cells));
    // The uniform initial velocity, at every cell centre.
    assert!(velocity.chunks(3).all(|v| v == [0.1, 0.0, 0.0]));
    let (_, time) = vti.array("TimeValue");
    assert_eq!(time, [0.0]);
    let (c, mask) = vti.array("body_mask");
    assert_eq!((c, mask.len()), (1, cells));
    // Cell (10, 8) holds the cylinder's centre (0.1, 0.081); cell (0, 0) is far from it.
    assert!(mask[10 + 32 * 8] > 0.99 && mask[0] == 0.0);
    assert_eq!(vti.array("vorticity").0, 1);
    assert!(vti.array("pressure").1.iter().all(|&p| p == 0.0));
    // A uniform stream has no velocity gradient: Q = 0 on every cell.
    let (c, q) = vti.array("q_criterion");
    assert!(c == 1 && q.len() == cells && q.iter().all(|&q| q == 0.0));
    let pvd = std::fs::read_to_string(out.join("fields.pvd")).unwrap();
    assert!(
        pvd.contains("<DataSet timestep=\"0e0\" part=\"0\" file=\"fields/step-00000000.vti\"/>")
    );
    let later = newest(&out.join("fields"));
    let later = Vti::read(&later);
    let pmax = later
        .array("pressure")
        .1
        .iter()
        .fold(0.0, |m: f64, v| m.max(v.abs()));
    assert!(pmax > 0.0, "no pressure in the last snapshot");
    read_back_with_python_vtk(&out);
}

#[test]
fn a_sphere_runs_in_3d_with_vector_vorticity() {
    let dir = scratch("sphere");
    let case = r#"
dimension = 3
end_time = 0.05
[fluid]
density = 1000.0
viscosity = 1e-4
[grid]
cells = [16, 8, 8]
extent = [0.16, 0.08, 0.08]
[boundaries]
x_low = { type = "inflow", velocity = [0.1, 0.0, 0.0] }
x_high = { type = "outflow" }
y_low = { type = "slip" }
y_high = { type = "slip" }
z_low = { type = "slip" }
z_high = { type = "slip" }
[[bodies]]
shape = "sphere"
centre = [0.05, 0.04, 0.04]
radius = 0.015
[output]
field_interval = 0.05
[reference]
velocity = 0.1
length = 0.03
"#;
    let case = write_case(&dir, case);
    let out = dir.join("out");
    run_ok(&case, &out, &[]);
    let vti = Vti::read(&newest(&out.join("fields")));
    assert!(vti.header.contains("WholeExtent=\"0 16 0 8 0 8\""));
    assert_eq!(vti.array("vorticity").0, 3);
    let header = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    assert!(
        header.starts_with("step,")
            && header
                .lines()
                .next()
                .unwrap()
                .ends_with("b0_mx_N_m,b0_my_N_m,b0_mz_N_m")
    );
    read_back_with_python_vtk(&out);
}

/// Runs `tests/read_vtk.py` on a run directory with a Python that has the `vtk` package: the
/// one in `BURSTCOAST_PYTHON`, else `target/pyvtk` (made by `.ci/run`), else `python3`. Without
/// one the check is skipped, except under CI (`CI` set), where it must be there.
fn read_back_with_python_vtk(run: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let candidates = [
        std::env::var("BURSTCOAST_PYTHON").ok().map(PathBuf::from),
        Some(root.join("target/pyvtk/bin/python")),
        Some(PathBuf::from("python3")),
    ];
    let has_vtk = |py: &PathBuf| {
        std::process::Command::new(py)
            .args(["-c", "import vtkmodules.vtkIOXML"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let Some(python) = candidates.into_iter().flatten().find(has_vtk) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI needs Python with the vtk package (see .ci/run)"
        );
        eprintln!("skipping the VTK read-back: no Python with the vtk package");
        return;
    };
    let o = std::process::Command::new(&python)
        .arg(root.join("tests/read_vtk.py"))
        .arg(run)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "read_vtk.py: {said}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(said.starts_with("read_vtk: OK"), "{said}");
}
