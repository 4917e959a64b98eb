//! `burstcoast fish-mesh --out FILE.stl`: the built-in 3D fish's straight body (the stefan width and
//! height, elliptic sections) as a closed STL surface in body lengths, to check a meshed fish
//! against the profiled one or to start a fish of one's own from (`[fish] mesh`, docs/OUTPUTS.md).

use anyhow::{Result, bail};
use std::path::PathBuf;
use swimmer::mesh_body::{MeshBody, TriangleMesh};
use swimmer::section::StraightBody;

/// Arguments of `burstcoast fish-mesh`.
#[derive(clap::Args, Debug)]
pub struct FishMeshArgs {
    /// The STL file to write (binary).
    #[arg(long)]
    pub out: PathBuf,
    /// Sections along the body (graded towards the round snout), at least 2.
    #[arg(long, default_value_t = 200)]
    pub rings: usize,
    /// Points round each section (rounded up to a multiple of 4), at least 4.
    #[arg(long, default_value_t = 96)]
    pub around: usize,
}

/// Writes the mesh and prints its size, volume and area.
pub fn run(args: &FishMeshArgs) -> Result<()> {
    if args.rings < 2 {
        bail!(
            "--rings: {} is not allowed; expected at least 2 sections",
            args.rings
        );
    }
    if args.around < 4 {
        bail!(
            "--around: {} is not allowed; expected at least 4 points",
            args.around
        );
    }
    if !args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"))
    {
        bail!(
            "--out: {} is not allowed; expected a file name ending in .stl",
            args.out.display()
        );
    }
    let body = StraightBody::carangiform(1.0);
    let mesh = TriangleMesh::of_sections(&body, args.rings, args.around);
    let check = MeshBody::new(&mesh, 1.0, 16)?;
    cases::mesh_file::write_stl(&args.out, &mesh)?;
    println!(
        "{}: {} triangles, volume {:.6e} L³ (elliptic sections {:.6e}), area {:.6e} L²",
        args.out.display(),
        mesh.triangles.len(),
        check.volume(),
        body.volume(),
        check.wetted_area()
    );
    Ok(())
}
