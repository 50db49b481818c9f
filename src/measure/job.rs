//! `dropcal measure`: read the contact angles of particle files (one frame, or the frames of
//! an averaging window) and return them as one record, printed as text or JSON.

use super::{MeasureOptions, drop_shape::MISFIT_LIMIT, measure_window};
use crate::results::Readings;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// What to read and with which reader.
#[derive(Clone, Debug)]
pub struct MeasureJob {
    /// particle CSVs (x,y or x,y,z; wall rows skipped), frames of one droplet
    pub files: Vec<PathBuf>,
    pub options: MeasureOptions,
}

/// The angles of the files and what they were read from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    pub dim: usize,
    /// the reader's name (`measure.method`)
    pub method: String,
    pub frames: usize,
    /// fluid particles in the first frame
    pub n_particles: usize,
    #[serde(flatten)]
    pub angles: Readings,
    /// the contact points on the wall plane (x, up) (m)
    pub receding_contact_m: [f64; 2],
    pub advancing_contact_m: [f64; 2],
    pub contact_length_m: f64,
    /// a one-particle film along the wall beyond the upper and the lower contact point (m)
    pub film_above_m: f64,
    pub film_below_m: f64,
    /// particle spacing Δ (m)
    pub spacing_m: f64,
    /// particles in the side view, and the sections (or grid points) fitted
    pub n_profile: usize,
    pub n_surface: usize,
    /// the drop-shape fit's rms residual as a fraction of the bulk indicator
    pub misfit: f64,
    /// sections that needed the quadratic curvature term
    pub quadratic_sections: usize,
    /// the fitted interface of the last frame's mid-plane section (x, up) (m)
    pub profile_m: Vec<[f64; 2]>,
}

/// Read the files and measure them together. A missing or malformed file, frames of mixed
/// dimension, or a droplet the reader cannot read is an error naming the file(s).
pub fn run(job: &MeasureJob) -> Result<Measurement, String> {
    let mut dim = 0;
    let mut frames: Vec<Vec<Vec<f64>>> = Vec::new();
    for f in &job.files {
        let (d, pts) = crate::output::read_fluid_positions(f).map_err(|e| e.to_string())?;
        if dim != 0 && d != dim {
            return Err(format!("{}: a {d}D file among {dim}D frames", f.display()));
        }
        dim = d;
        frames.push(pts);
    }
    let Some(first) = frames.first() else {
        return Err("no particle file given".into());
    };
    let n_particles = first.len();
    fn fixed<const D: usize>(frames: &[Vec<Vec<f64>>]) -> Vec<Vec<[f64; D]>> {
        frames
            .iter()
            .map(|f| f.iter().map(|v| std::array::from_fn(|k| v[k])).collect())
            .collect()
    }
    let res = if dim == 2 {
        let p = fixed::<2>(&frames);
        let refs: Vec<&[[f64; 2]]> = p.iter().map(|f| f.as_slice()).collect();
        measure_window::<2>(&refs, &job.options)
    } else {
        let p = fixed::<3>(&frames);
        let refs: Vec<&[[f64; 3]]> = p.iter().map(|f| f.as_slice()).collect();
        measure_window::<3>(&refs, &job.options)
    };
    let r = res.map_err(|e| {
        let names: Vec<String> = job.files.iter().map(|f| f.display().to_string()).collect();
        format!("{}: {e}", names.join(", "))
    })?;
    Ok(Measurement {
        dim,
        method: job.options.method.name().to_string(),
        frames: r.frames,
        n_particles,
        angles: r.readings(),
        receding_contact_m: r.receding.contact_m,
        advancing_contact_m: r.advancing.contact_m,
        contact_length_m: r.contact_length_m,
        film_above_m: r.film_above_m,
        film_below_m: r.film_below_m,
        spacing_m: r.spacing_m,
        n_profile: r.n_profile,
        n_surface: r.n_surface,
        misfit: r.misfit,
        quadratic_sections: r.quadratic,
        profile_m: r.profile_m,
    })
}

impl Measurement {
    /// One JSON object, its keys sorted.
    pub fn to_json(&self) -> String {
        serde_json::to_value(self).expect("serialises").to_string()
    }
}

impl std::fmt::Display for Measurement {
    /// The angles, the contact and what the reader did, with a warning when the fitted profile
    /// misses the particles.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let up = if self.dim == 2 { "y" } else { "z" };
        let (r, a) = self.angles.both().expect("a measurement has both angles");
        writeln!(
            f,
            "receding  θR = {:6.2}° ± {:.2}°  at {up} = {:.4} mm",
            r.deg,
            r.err_deg,
            self.receding_contact_m[1] * 1e3
        )?;
        writeln!(
            f,
            "advancing θA = {:6.2}° ± {:.2}°  at {up} = {:.4} mm",
            a.deg,
            a.err_deg,
            self.advancing_contact_m[1] * 1e3
        )?;
        writeln!(
            f,
            "contact length {:.4} mm = {:.1} particle spacings (Δ = {:.4} mm); {} particles in the side view",
            self.contact_length_m * 1e3,
            self.contact_length_m / self.spacing_m,
            self.spacing_m * 1e3,
            self.n_profile
        )?;
        if self.film_above_m > 0.0 || self.film_below_m > 0.0 {
            writeln!(
                f,
                "film along the wall: {:.4} mm above, {:.4} mm below the contact points",
                self.film_above_m * 1e3,
                self.film_below_m * 1e3
            )?;
        }
        write!(
            f,
            "reader {} on {} frame(s), {} section(s){}; ± is one standard uncertainty",
            self.method,
            self.frames,
            self.n_surface,
            if self.quadratic_sections > 0 {
                format!(
                    ", {} of them beyond the Young–Laplace model (quadratic curvature term)",
                    self.quadratic_sections
                )
            } else {
                String::new()
            }
        )?;
        if self.misfit > MISFIT_LIMIT {
            write!(
                f,
                "\nwarning: the fitted profile misses the particles by {:.0} % of the bulk indicator (rms): the section is not droplet-shaped and its angles are unreliable",
                100.0 * self.misfit
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(files: Vec<PathBuf>) -> MeasureJob {
        MeasureJob {
            files,
            options: MeasureOptions::default(),
        }
    }

    #[test]
    fn bad_inputs_are_errors_that_name_the_file() {
        assert_eq!(run(&job(Vec::new())).unwrap_err(), "no particle file given");
        let dir = std::env::temp_dir().join(format!("dropcal-measure-job-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (two, three) = (dir.join("two.csv"), dir.join("three.csv"));
        std::fs::write(&two, "x,y\n0.0,0.0\n0.001,0.0\n").unwrap();
        std::fs::write(&three, "x,y,z\n0.0,0.0,0.0\n").unwrap();
        let e = run(&job(vec![two.clone(), three.clone()])).unwrap_err();
        assert_eq!(e, format!("{}: a 3D file among 2D frames", three.display()));
        // a readable file with too few particles: the reader's error, with the file's name
        let e = run(&job(vec![two.clone()])).unwrap_err();
        assert!(
            e.starts_with(&format!("{}: too few particles", two.display())),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
