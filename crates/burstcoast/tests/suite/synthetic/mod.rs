//! A synthetic database with exact burst series, shared by the fit and report tests.

use std::path::Path;

use gait::Database;
use gait::database::BurstSample;

/// The surrogate with exact series U = U_T (1 − exp(−a t f sqrt(A/L))), P = P_T, 20 samples per cycle.
pub fn with_series(db: Database, a: f64) -> Database {
    let mut series = Vec::new();
    for b in &db.bursts {
        let root = b.amplitude.sqrt();
        for k in 0..=20 * ((1.5 / root).ceil() as u32 + 1) {
            let time = f64::from(k) / (20.0 * b.frequency);
            series.push(BurstSample {
                frequency: b.frequency,
                alpha: b.alpha,
                time,
                velocity: b.terminal_velocity * (1.0 - (-a * time * b.frequency * root).exp()),
                power: b.terminal_power,
                thrust: None,
            });
        }
    }
    db.with_series(series).expect("valid series")
}

/// Writes the database's files into `dir`.
pub fn write(db: &Database, dir: &Path) {
    std::fs::create_dir_all(dir).expect("folder");
    for (name, contents) in db.to_files().expect("encodable") {
        std::fs::write(dir.join(name), contents).expect("write");
    }
}
