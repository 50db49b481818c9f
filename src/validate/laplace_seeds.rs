//! The Laplace rows over several jitter seeds: each seed's free drops give their own lines, and
//! the seeds' mean and spread judge the 10 % bar. Within one run the drops scatter about a line
//! 1.5–4× beyond their sampling errors (χ²_ν 2–17: each drop keeps a tension of its own over a
//! run), so one run's slope is uncertain by ± 0.13–0.38 of the mean field where its sampling
//! error says ± 0.06, and the seeds' lines spread as the widened errors say (docs/physics.md,
//! finding 31). Independent seeds make the spread an error that needs no model of the drops.

use super::*;

/// The free drops of one plan at several jitter seeds, and every route's σ over them.
#[derive(Clone, Debug, Serialize)]
pub struct LaplaceSeeds {
    pub dim: usize,
    /// the jitter seeds (`scene.seed`), one run each
    pub seeds: Vec<u64>,
    /// each seed's drops and lines, in the order of `seeds`
    pub runs: Vec<Laplace>,
    /// each route over the seeds, in the order of [`ROUTES`]
    pub routes: Vec<SeedSpread>,
}

/// One route's reading over the seeds, as a multiple of its reference.
#[derive(Clone, Debug, Serialize)]
pub struct SeedSpread {
    pub route: String,
    /// each seed's reading (NaN where a run gave none), in the order of the seeds
    pub each: Vec<f64>,
    /// the mean of the seeds that gave a reading, their standard deviation and the mean's
    /// standard error sd/√n; NaN without a reading, sd and se NaN with one
    pub mean: f64,
    pub sd: f64,
    pub se: f64,
    /// how many seeds gave a reading
    pub n: usize,
    /// the mean ± t·se, t Student's 97.5 % quantile for n − 1 degrees of freedom
    /// ([`student_interval`]; 4.30 for three seeds, 2.26 for ten): the 95 % interval if the
    /// seeds' readings scatter normally, which is not measured here; NaN with fewer than two
    pub lo: f64,
    pub hi: f64,
}

/// A route: its name, its reading of one run as a multiple of its reference, and its band.
pub struct Route {
    pub name: &'static str,
    pub read: fn(&Laplace, usize) -> f64,
    pub band: (f64, f64),
    /// a tension, whose reference is the mean-field σ (else a bare ratio whose reference is 0)
    pub tension: bool,
}

impl Route {
    /// A tension route: read as a multiple of the mean-field σ, judged within 10 % of it.
    const fn tension(name: &'static str, read: fn(&Laplace, usize) -> f64) -> Self {
        Route {
            name,
            read,
            band: (0.9, 1.1),
            tension: true,
        }
    }
}

/// The routes read over the seeds: the four Laplace lines and the two surface routes against
/// the mean-field σ (the issue's 10 %), and the mechanical line's intercept against the
/// smallest Laplace jump (below 10 % of it).
pub const ROUTES: [Route; 7] = [
    Route::tension(laplace::row::MECH_LINE, |l, _| l.mech.sigma / l.sigma_kb),
    Route::tension(laplace::row::MECH_ORIGIN, |l, _| {
        l.mech_0.sigma / l.sigma_kb
    }),
    Route::tension(laplace::row::MECH_TENSION_SURFACE, |l, _| {
        l.mech_st.sigma / l.sigma_kb
    }),
    Route::tension(laplace::row::EOS_LINE, |l, _| l.eos.sigma / l.sigma_kb),
    Route::tension(laplace::row::ENERGY_ROUTE, |l, _| {
        l.sigma_energy / l.sigma_kb
    }),
    Route::tension(laplace::row::VIRIAL_ROUTE, |l, _| {
        l.sigma_virial / l.sigma_kb
    }),
    Route {
        name: laplace::row::MECH_INTERCEPT,
        read: |l, dim| l.mech.intercept_pa / smallest_jump(l, dim),
        band: (-0.1, 0.1),
        tension: false,
    },
];

/// The mean, standard deviation and standard error of the finite values of `each`.
pub fn seed_spread(route: &str, each: Vec<f64>) -> SeedSpread {
    let read = each.iter().copied().filter(|v| v.is_finite());
    let n = read.clone().count();
    let (mean, sd) = match crate::stats::mean_and_variance(read) {
        Some((m, _)) if n == 1 => (m, f64::NAN),
        Some((m, var)) => (m, var.sqrt()),
        None => (f64::NAN, f64::NAN),
    };
    let se = sd / (n as f64).sqrt();
    let (lo, hi) = student_interval(mean, se, n);
    SeedSpread {
        route: route.into(),
        each,
        mean,
        sd,
        se,
        n,
        lo,
        hi,
    }
}

/// `mean` ± t·`se`, t the 97.5 % quantile of Student's t for `n` − 1 degrees of freedom: with
/// few seeds their sd is itself uncertain, and the interval widens for it. NaN below two.
pub fn student_interval(mean: f64, se: f64, n: usize) -> (f64, f64) {
    let t = crate::stats::t_975(n as f64 - 1.0)
        .filter(|_| n >= 2)
        .unwrap_or(f64::NAN);
    (mean - t * se, mean + t * se)
}

impl LaplaceSeeds {
    /// Every route of [`ROUTES`] over the runs `runs` of the jitter seeds `seeds`.
    pub fn of_runs(dim: usize, seeds: Vec<u64>, runs: Vec<Laplace>) -> Self {
        let routes = ROUTES
            .iter()
            .map(|r| seed_spread(r.name, runs.iter().map(|l| (r.read)(l, dim)).collect()))
            .collect();
        LaplaceSeeds {
            dim,
            seeds,
            runs,
            routes,
        }
    }
}

/// The free drops of `masses` (mg) over `t_end` (s) at `n_seeds` jitter seeds, `base`'s
/// `scene.seed` and those after it (wrapping past the largest), all drops of all seeds in one
/// parallel batch, kept in `answers` as each finishes ([`free_drops`]).
pub fn laplace_seeds(
    base: &Config,
    masses: &[f64],
    t_end: f64,
    n_seeds: usize,
    answers: Option<&crate::farm::Answers>,
) -> Result<LaplaceSeeds, String> {
    let seeds: Vec<u64> = (0..n_seeds as u64)
        .map(|k| base.scene.seed.wrapping_add(k))
        .collect();
    let bases: Vec<Config> = seeds
        .iter()
        .map(|&s| {
            let mut c = base.clone();
            c.scene.seed = s;
            c
        })
        .collect();
    let runs = free_drops(&bases, masses, t_end, answers)?
        .into_iter()
        .zip(&bases)
        .map(|(drops, b)| Laplace::of_drops(drops, b))
        .collect();
    Ok(LaplaceSeeds::of_runs(base.scene.dim, seeds, runs))
}

/// The Laplace rows of saved `validate --laplace` folders of one parameter set at different
/// seeds (each with its `config.toml` and `validation.json`), the lines refitted from the saved
/// drops ([`Laplace::of_drops`]), so folders of older builds read as the current one would.
/// A folder of a validation at several seeds gives each of them. A seed's drops may come from
/// several folders (a larger drop run later beside the first ones; a drop both hold is read
/// once where their records agree, one run), and `masses` (mg) chooses the drops each seed's
/// line goes through; without it every seed needs the first seed's masses. An error names the
/// folder or seed: another parameter set (other than `scene.seed`), a seed's drop of one mass
/// whose records differ between two folders, a seed without one of the masses, fewer than two
/// masses or seeds.
pub fn laplace_seeds_of_folders(
    dirs: &[std::path::PathBuf],
    masses: Option<&[f64]>,
) -> Result<LaplaceSeeds, String> {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
    let mut first: Option<Config> = None;
    let mut gathered: Vec<Gathered> = Vec::new();
    for dir in dirs {
        let (cfg, each) = saved_drops(dir)?;
        let mut unseeded = cfg.clone();
        unseeded.scene.seed = 0;
        if *first.get_or_insert_with(|| unseeded.clone()) != unseeded {
            return Err(format!(
                "{}: another parameter set than {} (its config.toml differs in more than scene.seed)",
                dir.display(),
                dirs[0].display()
            ));
        }
        for (seed, drops) in each {
            let k = match gathered.iter().position(|g| g.seed == seed) {
                Some(k) => k,
                None => {
                    let mut config = cfg.clone();
                    config.scene.seed = seed;
                    gathered.push(Gathered {
                        seed,
                        config,
                        drops: Vec::new(),
                    });
                    gathered.len() - 1
                }
            };
            let kept = &mut gathered[k].drops;
            for d in drops {
                if masses.is_some_and(|m| !m.iter().any(|&m| same(m, d.mass_mg))) {
                    continue;
                }
                if let Some((e, from)) = kept.iter().find(|(e, _)| same(e.mass_mg, d.mass_mg)) {
                    if same_run(e, &d) {
                        continue;
                    }
                    return Err(format!(
                        "{}: seed {seed}'s {} mg drop differs from the one read from {} (choose the drops with --laplace-masses)",
                        dir.display(),
                        crate::output::short(d.mass_mg),
                        from.display()
                    ));
                }
                kept.push((d, dir));
            }
        }
    }
    let mut want: Vec<f64> = match masses {
        Some(m) => m.to_vec(),
        None => gathered
            .first()
            .map(|g| g.drops.iter().map(|(d, _)| d.mass_mg).collect())
            .unwrap_or_default(),
    };
    want.sort_by(f64::total_cmp);
    if want.len() < 2 {
        return Err("a line through the centre pressures needs at least two drop masses".into());
    }
    let (mut seeds, mut runs, mut dim) = (Vec::new(), Vec::new(), 0);
    for g in gathered {
        let (seed, cfg, mut kept) = (g.seed, g.config, g.drops);
        kept.sort_by(|a, b| a.0.mass_mg.total_cmp(&b.0.mass_mg));
        let have: Vec<f64> = kept.iter().map(|(d, _)| d.mass_mg).collect();
        if have.len() != want.len() || !have.iter().zip(&want).all(|(&a, &b)| same(a, b)) {
            return Err(format!(
                "seed {seed} has drops of {have:?} mg in these folders where the line needs {want:?} mg"
            ));
        }
        dim = cfg.scene.dim;
        seeds.push(seed);
        runs.push(Laplace::of_drops(
            kept.into_iter().map(|(d, _)| d).collect(),
            &cfg,
        ));
    }
    if seeds.len() < 2 {
        return Err("the Laplace rows over seeds need the free drops of at least two seeds".into());
    }
    Ok(LaplaceSeeds::of_runs(dim, seeds, runs))
}

/// Whether two saved drops are one run: every field of their records equal but the mass's last
/// digits (a saved record of an unrounded scaled plan mass, 16.874999999999993 mg, against 16.875
/// given).
fn same_run(a: &FreeDrop, b: &FreeDrop) -> bool {
    let record = |d: &FreeDrop| {
        let mut v = serde_json::to_value(d).expect("serialises");
        v.as_object_mut().map(|o| o.remove("mass_mg"));
        v
    };
    record(a) == record(b)
}

/// A seed's drops gathered from saved folders.
struct Gathered<'a> {
    seed: u64,
    /// the parameter set at this seed
    config: Config,
    /// each drop with the folder it came from
    drops: Vec<(FreeDrop, &'a std::path::Path)>,
}

/// Each seed's free drops, with its seed.
type SeedDrops = Vec<(u64, Vec<FreeDrop>)>;

/// A saved validation folder's parameter set and its free drops, each seed's: the first seed's
/// (`laplace`), or every seed's where it ran several (`laplace_seeds`).
fn saved_drops(dir: &std::path::Path) -> Result<(Config, SeedDrops), String> {
    #[derive(Deserialize)]
    struct Saved {
        laplace: SavedDrops,
        #[serde(default)]
        laplace_seeds: Option<SavedSeeds>,
    }
    #[derive(Deserialize)]
    struct SavedDrops {
        drops: Vec<FreeDrop>,
    }
    #[derive(Deserialize)]
    struct SavedSeeds {
        seeds: Vec<u64>,
        runs: Vec<SavedDrops>,
    }
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    let cfg = Config::from_toml_text(&read("config.toml")?)
        .map_err(|e| format!("{}: {e}", dir.join("config.toml").display()))?;
    let saved: Saved = serde_json::from_str(&read("validation.json")?).map_err(|e| {
        format!(
            "{}: not a validation with free drops ({e})",
            dir.join("validation.json").display()
        )
    })?;
    let each = match saved.laplace_seeds {
        Some(s) => s
            .seeds
            .into_iter()
            .zip(s.runs.into_iter().map(|r| r.drops))
            .collect(),
        None => vec![(cfg.scene.seed, saved.laplace.drops)],
    };
    Ok((cfg, each))
}

/// `dropcal report --laplace-seeds`: the Laplace rows over the saved folders `dirs`, each
/// seed's line through its drops of `masses` (mg; all of the first seed's without it;
/// [`laplace_seeds_of_folders`]), written into `out` as laplace-seeds.md (the rows and each
/// seed), .csv (the rows) and .json (the record), each atomically; returns the Markdown's path.
pub fn write_laplace_seeds(
    out: &std::path::Path,
    dirs: &[std::path::PathBuf],
    masses: Option<&[f64]>,
) -> Result<std::path::PathBuf, String> {
    let seeds = laplace_seeds_of_folders(dirs, masses)?;
    let checks = laplace_seed_checks(&seeds);
    let from: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    let drops: Vec<String> = seeds.runs.first().map_or(Vec::new(), |l| {
        l.drops
            .iter()
            .map(|d| crate::output::short(d.mass_mg))
            .collect()
    });
    let md = format!(
        "{}\nFrom: {}; each seed's drops of {} mg\n",
        laplace_seeds_markdown(&seeds, &checks),
        from.join(", "),
        drops.join(", ")
    );
    let json = serde_json::to_string_pretty(&seeds).expect("serialises");
    let files: [(&str, &[u8]); 3] = [
        ("laplace-seeds.md", md.as_bytes()),
        ("laplace-seeds.csv", &csv(&checks)),
        ("laplace-seeds.json", json.as_bytes()),
    ];
    crate::output::write_files(out, &files)?;
    Ok(out.join("laplace-seeds.md"))
}

/// Where the seeds' interval `(lo, hi)` of a route's mean lies against its band: inside,
/// outside, or across an edge, where these seeds cannot tell on which side the route lies.
pub fn seed_decision((lo, hi): (f64, f64), band: (f64, f64)) -> &'static str {
    if !(lo.is_finite() && hi.is_finite()) {
        "no spread to decide by"
    } else if lo > band.0 && hi < band.1 {
        "inside the band"
    } else if hi < band.0 || lo > band.1 {
        "outside the band"
    } else {
        "across an edge of the band: these seeds do not decide it"
    }
}

/// The rows of the seeds' means: each route's mean against its reference (the mean-field σ,
/// or 0 for the intercept), passing when the mean lies in the route's band; the note gives
/// each seed's reading, the spread and where the mean's Student interval lies against the
/// band.
pub fn laplace_seed_checks(s: &LaplaceSeeds) -> Vec<Check> {
    let kb = s.runs.first().map_or(f64::NAN, |l| l.sigma_kb);
    ROUTES
        .iter()
        .zip(&s.routes)
        .map(|(r, sp)| {
            let each: Vec<String> = s
                .seeds
                .iter()
                .zip(&sp.each)
                .map(|(seed, v)| format!("{seed}: {v:.3}"))
                .collect();
            let note = format!(
                "{} of {} seeds read (seed: reading {}); sd {:.4}, ± {:.4} the mean's standard error (sd/√n); the mean's Student 95 % interval, {:.3} to {:.3}, lies {}",
                sp.n,
                s.seeds.len(),
                each.join(", "),
                sp.sd,
                sp.se,
                sp.lo,
                sp.hi,
                seed_decision((sp.lo, sp.hi), r.band)
            );
            let name = format!("{}, mean over {} seeds", r.name, s.seeds.len());
            if r.tension {
                Check::ratio(name, sp.mean * kb, kb, "N/m", r.band, note)
            } else {
                Check::within(name, sp.mean, r.band, note)
            }
        })
        .collect()
}

/// The seeds as a Markdown document: the rows of their means, then [`seeds_table`].
pub fn laplace_seeds_markdown(s: &LaplaceSeeds, checks: &[Check]) -> String {
    format!(
        "# The Laplace rows over {} jitter seeds, {}D\n\nEach seed's free drops give their own lines; the rows judge the seeds' mean, its error the seeds' spread (docs/physics.md, finding 31). The mean-field σ is {:.4} N/m.\n\n{}\n{}",
        s.seeds.len(),
        s.dim,
        s.runs.first().map_or(f64::NAN, |l| l.sigma_kb),
        markdown(checks),
        seeds_table(s)
    )
}

/// One line per seed with its routes, δ and the mechanical line's χ²_ν.
pub fn seeds_table(s: &LaplaceSeeds) -> String {
    let mut t = String::from(
        "## Each seed\n\nσ as multiples of the mean field; δ the drops' mean R − r_t in Δx; χ²_ν the drops' scatter about the line against 1/R.\n\n| seed | vs 1/R | through 0 | vs 1/(R − δ) | EOS | σ_E | σ_V | intercept / smallest jump | δ (Δx) | χ²_ν |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (k, (seed, l)) in s.seeds.iter().zip(&s.runs).enumerate() {
        let r: Vec<String> = s
            .routes
            .iter()
            .map(|sp| format!("{:.3}", sp.each[k]))
            .collect();
        t += &format!(
            "| {seed} | {} | {:.2} | {:.1} |\n",
            r.join(" | "),
            l.tension_depth_m / l.dx_m,
            l.mech.chi2_nu
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three readings 1.0, 1.2, 1.4: mean 1.2, sd 0.2, se 0.2/√3; a NaN seed is left out of
    /// the mean and counted out of n; one reading has no spread.
    #[test]
    fn the_seed_spread_follows_its_formulas() {
        let s = seed_spread("r", vec![1.0, 1.2, f64::NAN, 1.4]);
        assert_eq!(s.n, 3);
        assert!((s.mean - 1.2).abs() < 1e-12);
        assert!((s.sd - 0.2).abs() < 1e-12);
        assert!((s.se - 0.2 / 3f64.sqrt()).abs() < 1e-12);
        let one = seed_spread("r", vec![0.9]);
        assert_eq!((one.n, one.mean), (1, 0.9));
        assert!(one.sd.is_nan() && one.se.is_nan());
        assert!(seed_spread("r", vec![f64::NAN]).mean.is_nan());
    }

    /// Student's interval: t = 4.303 for three seeds, 2.262 for ten; none for one.
    #[test]
    fn the_seeds_interval_is_students() {
        let (lo, hi) = student_interval(1.2, 0.1, 3);
        assert!((hi - 1.2 - 0.4303).abs() < 1e-4 && (1.2 - lo - 0.4303).abs() < 1e-4);
        let (lo, hi) = student_interval(1.0, 0.1, 10);
        assert!((hi - lo - 2.0 * 0.2262).abs() < 1e-4, "{lo} {hi}");
        assert!(student_interval(1.0, 0.1, 1).0.is_nan());
        let s = seed_spread("r", vec![1.0, 1.2, 1.4]);
        assert!(
            (s.hi - 1.2 - 4.3027 * 0.2 / 3f64.sqrt()).abs() < 1e-3,
            "{}",
            s.hi
        );
    }

    /// The band is decided only where the interval clears its edge.
    #[test]
    fn the_seeds_decide_the_band_only_where_their_interval_clears_it() {
        let band = (0.9, 1.1);
        assert!(seed_decision((0.95, 1.05), band).starts_with("inside"));
        assert!(seed_decision((0.85, 1.05), band).starts_with("across"));
        assert!(seed_decision((1.12, 1.3), band).starts_with("outside"));
        assert!(seed_decision((0.5, 0.8), band).starts_with("outside"));
        assert!(seed_decision((1.05, 1.2), band).starts_with("across"));
        assert!(seed_decision((f64::NAN, f64::NAN), band).starts_with("no spread"));
    }
}
