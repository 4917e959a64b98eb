use swimmer::*;
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let cpl = args.first().copied().unwrap_or(56.0) as usize;
    let tend = args.get(1).copied().unwrap_or(0.3);
    let kw = args.get(2).copied().unwrap_or(1.0);
    let und = Undulation::continuous(10.0, 0.11).unwrap();
    let shape = FishShape::new(Profile::carangiform(), und, 0.02, 128).unwrap();
    let setup = SwimSetup {
        shape,
        fluid: Fluid::water(),
        window: Window { cells_per_length: cpl, ahead: 1.0, behind: 2.0, half_height: 1.0 },
        numerics: Numerics { cfl: 0.5, kernel_width: kw, pressure_tolerance: 1e-4 },
        motion: Motion::Free,
    };
    let mut s = Swimmer::new(setup).unwrap();
    let t0 = std::time::Instant::now();
    let mut k = 0;
    while s.last().time < tend {
        let r = s.step().unwrap();
        k += 1;
        if k % 20 == 0 {
            println!("t {:.4} U {:.5} L/s {:.3} v {:.5} w {:.3} T {:.3e} D {:.3e} Fx {:.3e} Ph {:.3e} Pb {:.3e} E {:.3e} x {:.5} cyc {:?}",
                r.time, r.speed, r.speed / 0.02, r.velocity[1], r.angular_velocity, r.thrust(), r.drag(), r.force[0], r.hydro_power, r.body_power, r.energy, r.position[0], r.cycles);
        }
    }
    eprintln!("{k} steps {:.1} s", t0.elapsed().as_secs_f64());
}
