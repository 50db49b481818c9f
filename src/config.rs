//! Scene, solver and run configuration: plain serde data with defaults from the thesis's
//! tables 4.1 (2D) and 4.5 (3D), loaded from TOML, overridden by `--set section.key=value`,
//! validated once with errors that name the field. Every run writes its resolved config.

use crate::sph::pairwise::{Profile, SUnit};
use crate::sph::wall::WetRule;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `data/start-3d.toml`, the 3D calibration's default start ([`Config::calibration_start`]).
pub const START_3D: &str = include_str!("../data/start-3d.toml");

/// A configuration error: always names the field, key or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{0}")]
    Invalid(String),
    #[error("cannot read config {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("malformed config {path}: {msg}")]
    Parse { path: String, msg: String },
}

fn invalid(msg: impl Into<String>) -> ConfigError {
    ConfigError::Invalid(msg.into())
}

/// The whole configuration of one simulation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub scene: SceneConfig,
    pub fluid: FluidConfig,
    pub sph: SphConfig,
    pub surface: SurfaceConfig,
    pub wall: WallConfig,
    pub run: RunConfig,
    pub measure: MeasureConfig,
}

/// The droplet.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// 2 or 3
    pub dim: usize,
    /// droplet mass (mg); picks the particle count (see [`crate::scene::particle_count`])
    pub mass_mg: f64,
    /// particle mass m (kg in 3D, kg/m per unit depth in 2D)
    pub particle_mass_kg: f64,
    /// number of fluid particles; 0 = from the mass
    pub n_particles: usize,
    /// lattice spacing Δx (m); 0 = h/2
    pub dx_m: f64,
    /// seeded random displacement of each start position, as a fraction of Δx (0 = a perfect
    /// lattice, which keeps its shape like an elastic solid)
    pub jitter: f64,
    /// seed of the jitter
    pub seed: u64,
    /// the droplet's starting shape on the lattice: `block` (the thesis's rectangular block) or
    /// `cap` (a half ball, in 2D a half disc, on the wall: no corners)
    pub start: StartShape,
    /// iterations of the packed start ([`crate::scene::packing`]): the jittered sites relaxed
    /// towards a uniform summation density inside the start's shape before the physics; 0 = the
    /// sites as they are (the thesis's)
    pub pack_iterations: usize,
    /// the cap start's contact angle (degrees, in [20, 160]): 90 = a half ball; a run started
    /// above and below the angle it should reach brackets its contact-angle hysteresis
    pub cap_angle_deg: f64,
    /// the particle count of a mass ([`crate::scene::particle_count`]) scaled by this and
    /// rounded where `n_particles` is 0: a drop on a lattice refined to f·Δx with its mass kept
    /// has f^−D of the base's particles (`validate --spacings`, [`crate::validate::refined`]);
    /// 1 = the count as it is
    #[serde(default = "one")]
    pub count_scale: f64,
}

/// The droplet's starting shape (`scene.start`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum StartShape {
    /// a rectangular block of lattice sites (thesis §4.1), its corners the first places a
    /// summation density's surface deficit collapses
    Block,
    /// the lattice sites nearest the wall point at the drop's centre: a half ball on the wall
    Cap,
}

/// The liquid.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidConfig {
    /// reference density ρ₀ (kg/m³)
    pub rho0: f64,
    /// artificial speed of sound c (m/s)
    pub c: f64,
    /// Tait exponent γ
    pub gamma: i32,
    /// gravitational acceleration (m/s²), pointing down the last axis
    pub g: f64,
}

/// Discretisation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SphConfig {
    /// the smoothing kernel: `quintic` (the thesis's) or `wendland-c2`
    pub kernel: crate::sph::kernel::KernelKind,
    /// kernel support radius h (m)
    pub h: f64,
    /// h/Δx: the lattice spacing is h divided by this when `scene.dx_m` is 0 (the thesis: 2)
    pub h_over_dx: f64,
    /// time step Δt (s); with `adaptive_dt` the upper bound of the step
    pub dt: f64,
    /// choose Δt each step as the largest one both CFL limits allow
    pub adaptive_dt: bool,
    /// CFL coefficient of Δt ≤ C h/c
    pub cfl_sound: f64,
    /// CFL coefficient of Δt ≤ C (h/|a|)^½
    pub cfl_force: f64,
    /// Verlet skin as a fraction of h: neighbour candidates are searched within h(1 + skin) and
    /// searched again only when a particle has moved skin·h/2 (0 = search every step)
    pub skin: f64,
    /// `artificial` (Monaghan's α_Π, β_Π on approaching pairs, the thesis's) or `laminar`
    /// (the Monaghan–Cleary form of a physical viscosity `nu` on every pair)
    pub viscosity: crate::sph::viscosity::ViscosityKind,
    /// Monaghan α_Π (dimensionless)
    pub alpha_visc: f64,
    /// Monaghan β_Π (dimensionless)
    pub beta_visc: f64,
    /// kinematic viscosity ν of the `laminar` viscosity (m²/s; water: 1e-6)
    pub nu: f64,
    /// a smaller (or larger) laminar ν (m²/s) until `nu_start_until_s`: an agitated start in
    /// which the drop's contact line finds its place before water's ν brings it to rest
    /// (docs/physics.md, finding 11); 0 = `nu` throughout
    pub nu_start: f64,
    /// how long `nu_start` acts (s); 0 = not at all
    pub nu_start_until_s: f64,
    /// `summation` (ρᵢ = Σ mⱼWᵢⱼ, the thesis's) or `continuity` (dρ/dt integrated)
    pub density: crate::sph::density::DensityKind,
    /// δ-SPH density diffusion coefficient of the `continuity` density (0 = none; usual 0.1)
    pub delta: f64,
    /// particle shifting coefficient (0 = none; the shift is this × h² × the concentration
    /// gradient, tangential only at the free surface; usual 0.01–0.1)
    pub shifting: f64,
    /// XSPH coefficient ε (0 = none; Monaghan's 0.5): particles move with their velocity plus ε
    /// times their neighbours' kernel-weighted mean velocity relative to theirs
    /// ([`crate::sph::xsph`])
    pub xsph: f64,
    /// the pairwise thermostat's target velocity spread v_T per component (m/s; 0 = none): the
    /// fluid pairs get the dissipative and random forces of dissipative particle dynamics, which
    /// hold the particles' agitation about the local flow at v_T ([`crate::sph::thermostat`])
    #[serde(default)]
    pub thermostat_v: f64,
    /// the thermostat's dissipative rate Γ of one pair at zero distance (1/s; needed with
    /// `thermostat_v` > 0)
    #[serde(default)]
    pub thermostat_rate: f64,
    /// clamp the fluid's Tait pressure at zero: a summation density reads low at the free
    /// surface (down to about an eighth at a block corner), and the Tait law turns that deficit
    /// into a tension the pair force already models (false: the thesis's unclamped pressure)
    pub clamp_negative_pressure: bool,
    /// sum each particle's kernel values in list order, one after the other (true: the
    /// thesis's arithmetic, bit for bit), or in four interleaved partial sums that the
    /// compiler vectorises (false: the same sum rounded differently; judge it by seed
    /// ensembles, docs/performance.md)
    pub exact_sums: bool,
    /// sum each particle's fluid–fluid pair forces in four interleaved lanes, each pair's gᵢⱼ
    /// evaluated inside the sum from both of its particles (true: vectorised, the same terms
    /// rounded differently; judge it by seed ensembles, docs/performance.md), or with each gᵢⱼ
    /// evaluated once, stored and added in list order (false: the thesis's arithmetic, bit
    /// for bit)
    pub lane_forces: bool,
}

/// Cohesion and adhesion (the pairwise force).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceConfig {
    /// fluid–fluid strength s_ff (unit: see `s_unit`)
    pub s_ff: f64,
    /// fluid–wetted-wall strength s_fw
    pub s_fw: f64,
    /// fluid–non-wetted-wall strength s_fn
    pub s_fn: f64,
    /// `thesis` (cos 0.5πq) or `tartakovsky` (−cos 1.5πq)
    pub profile: Profile,
    /// fluid–fluid repulsive core q₀ (fraction of h): when > 0 the fluid–fluid force is the
    /// core profile, repulsive below q₀, attractive beyond (0 = `profile`)
    pub core_ff: f64,
    /// fluid–wall repulsive core q₀, likewise (0 = `profile`)
    pub core_fw: f64,
    /// the fluid–wall force's repulsive part (f < 0, inside its core) at the fluid–fluid
    /// strength s_ff whatever the wettability, so only the attraction scales with s_fw and s_fn
    /// (the wall's excluded volume fixed: the sharp-kink premise of Young's relation); false:
    /// the whole profile at s_fw or s_fn
    pub fw_fixed_core: bool,
    /// the fluid–wall pair force's support as a fraction β of h: f(r/(βh)) for r ≤ βh, zero
    /// beyond, so a fluid particle feels the wall's adhesion only from its nearest rows and
    /// the wetted and dry strengths mix less at the contact line (1: the kernel's support, the
    /// thesis's). The pressure and viscous terms keep h; the mean field of the wall scales
    /// as β^(D+2) ([`crate::validate::fw_moment`]). In [0.25, 1]
    #[serde(default = "one")]
    pub fw_support: f64,
    /// how s is read: `si`, `mm-mg-ms` or `acceleration`
    pub s_unit: SUnit,
}

/// The wall of fixed particles.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    /// whether there is a wall at all
    pub enabled: bool,
    /// particle layers (their thickness layers·Δx must be at least h)
    pub layers: usize,
    /// how far the wall reaches below the block's bottom (m): the droplet's path
    pub below_m: f64,
    /// how far above the block's top (m)
    pub above_m: f64,
    /// lateral margin each side of the block, 3D only (m)
    pub lateral_margin_m: f64,
    /// `distance`, `cell` or `coverage`, see [`crate::sph::wall`]
    pub wet_rule: WetRule,
    /// wet radius of the distance rule, in units of Δx
    pub wet_radius_dx: f64,
    /// the coverage rule's φ: the fraction of a wall particle's empty density share
    /// (ρ₀ − its wall part) the fluid must fill to wet it ([`crate::sph::wall::wets_by_coverage`])
    #[serde(default = "default_wet_coverage")]
    pub wet_coverage: f64,
    /// clamp the wall particles' EOS pressure at zero. A wall particle's summation density
    /// lacks the half space behind it, so without the clamp a dry wall reads ρ ≈ ρ₀/2 and a
    /// pressure near −B that sucks fluid into the wall (an artefact of the layer count).
    pub clamp_negative_pressure: bool,
    /// `summation` (the wall's own equation of state, the thesis's), `extrapolated` (the
    /// pressure of the fluid beside it, Adami et al. 2012) or `zero` (none: the fluid's own
    /// pressure pushes it off the wall); see [`crate::sph::wall`]
    pub pressure: crate::sph::wall::WallPressure,
    /// wall particle mass over the fluid's (1: the thesis's): above 1 the wall's summation
    /// density, and so its pressure, rises to the fluid's cohesion-compressed level
    pub mass_ratio: f64,
    /// scale the wall's pressure push on a fluid particle by that wall particle's strength over
    /// the fluid's (s_fw/s_ff wetted, s_fn/s_ff dry): a wall that is r times the fluid in its
    /// whole interaction, repulsion included, which is what Young's mean-field relation
    /// cos θ = 2r − 1 presumes (false: the thesis's full push)
    pub scaled_push: bool,
    /// a free-slip wall: no viscous term between fluid and wall particles, so the wall resists
    /// the fluid's motion along it only through the pressure and pair forces (false: the
    /// viscous no-slip coupling, the thesis's)
    pub slip: bool,
    /// lateral displacement of each wall particle, uniform in ±jitter·Δx along the wall's
    /// face (its layers keep their depth): an amorphous face without the square lattice's
    /// hollows, which a layered liquid registers with (docs/physics.md, finding 13; 0: the
    /// thesis's lattice). Drawn from its own stream of `scene.seed`.
    pub jitter: f64,
    /// D (m²/s²) of Monaghan's repulsive boundary force on the wall's face
    /// ([`crate::sph::wall::boundary_acceleration`]; 0: none, the thesis's)
    pub boundary_d: f64,
    /// its range r₀ over Δx
    pub boundary_r0_dx: f64,
    /// a factor on the wall particles' pressure push (1: the thesis's; 0: none, the fluid
    /// kept out by the pair force's core and the boundary force alone)
    pub push_factor: f64,
    /// whether the wall particles count in the fluid's summation density (true: the thesis's
    /// dynamic boundary, a fluid particle at the wall sees a full kernel and the bulk's
    /// pressure). False: the fluid at the wall has a free surface's density deficit, and
    /// with `push_factor = 0` the wall acts on the fluid only through the pair force and the
    /// boundary force, the hard wall of the sharp-kink mean field (docs/physics.md, finding 14)
    pub in_density: bool,
}

fn default_wet_coverage() -> f64 {
    0.5
}

fn one() -> f64 {
    1.0
}

/// The run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// simulated end time (s)
    pub t_end: f64,
    /// gravity is off before this time, so surface tension can round the block (s)
    pub t_gravity: f64,
    /// gravity rises linearly to g over this time from `t_gravity` (s; 0 = switched on)
    pub gravity_ramp: f64,
    /// a damped start: for this long (s; 0 = none, the thesis's) the velocities decay with
    /// time constant `relax_tau_s`, so a start whose surface particles the Tait tension pulls
    /// in hard settles instead of collapsing
    pub relax_s: f64,
    /// the damped start's time constant τ (s): v ← v·exp(−Δt/τ) every step
    pub relax_tau_s: f64,
    /// interval of the time-series samples (s)
    pub sample_dt: f64,
    /// largest ρ/ρ₀ − 1 before the run counts as blown up
    pub max_compression: f64,
    /// how far beyond the wall (or, without a wall, the block) a particle may go (m)
    pub domain_margin_m: f64,
    /// stop before `t_end` once the status is decided and the angles have settled (see
    /// [`crate::run::settled`])
    #[serde(default)]
    pub early_stop: bool,
}

/// Reading angles and status (see [`crate::measure`] and [`crate::measure::status`]).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeasureConfig {
    /// the angle reader: `drop-shape` (a Young–Laplace profile fitted to the whole section) or
    /// `circle` (circles in windows at the contact points); see [`crate::measure`]
    pub method: crate::measure::Method,
    /// bootstrap replicates of the drop-shape reading of the averaging window (0: none)
    pub bootstrap: usize,
    /// 3D drop-shape reader: sections read on each side of the mid-plane at most (1 Δ apart,
    /// out to a fifth of the contact length) for the window's angles; the time series'
    /// readings use the mid-plane alone
    pub planes: usize,
    /// the circle reader's 3D side-view slab width, and the side views' width, in particle
    /// spacings
    pub slab_width_dx: f64,
    /// the summary's angles are the mean over this last fraction of the run (0 = the end only)
    pub angle_window: f64,
    /// a droplet whose centre of mass slides down faster than this is `moving` (mm/s)
    pub status_threshold_mm_s: f64,
    /// the status fit uses this last fraction of the time since gravity came on
    pub status_window: f64,
    /// measure the angles at every time-series sample (the thesis's θR-against-time figures)
    pub angles_in_timeseries: bool,
}

/// The first key of `table` whose value alone, set over `defaults`, fails to deserialise (a
/// type error such as a negative count), with its value and the parser's message: so an error
/// names the key.
fn first_bad_key(defaults: &Config, table: &toml::Table) -> Option<(String, toml::Value, String)> {
    let base = toml::Table::try_from(defaults).ok()?;
    for (section, vt) in table {
        for (key, v) in vt.as_table()? {
            if base.get(section).and_then(|b| b.get(key)) == Some(v) {
                continue;
            }
            let mut one = base.clone();
            one.get_mut(section)?
                .as_table_mut()?
                .insert(key.clone(), v.clone());
            if let Err(e) = toml::Value::Table(one).try_into::<Config>() {
                return Some((
                    format!("{section}.{key}"),
                    v.clone(),
                    e.message().to_string(),
                ));
            }
        }
    }
    None
}

/// A value check's error unless v is a finite positive number.
fn positive(name: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(format!(
            "{name} must be a positive number (got {v})"
        )))
    }
}

/// … unless v is finite and ≥ 0.
fn non_negative(name: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(format!("{name} must be ≥ 0 (got {v})")))
    }
}

/// … unless v is finite and in [lo, hi].
fn in_range(name: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(invalid(format!("{name} must be in [{lo}, {hi}] (got {v})")))
    }
}

/// … unless v is finite.
fn finite(name: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(format!("{name} must be finite (got {v})")))
    }
}

impl Config {
    /// The thesis's parameters for `dim` (tables 4.1 and 4.5) with this tool's choices for what
    /// the thesis leaves open (jitter, wall extent, wet rule, viscosity, s reading).
    pub fn defaults(dim: usize) -> Result<Self, ConfigError> {
        let (m, c, h, dt, s_ff, s_fw, s_fn, t_end, t_gravity) = match dim {
            2 => (9.75693e-6, 15.0, 0.0002, 1e-6, 0.43, 0.47, 0.32, 0.5, 0.0),
            3 => (
                7.65031e-9, 8.0, 0.0004, 1e-5, 0.0375, 0.0375, 0.00005, 0.15, 0.05,
            ),
            _ => return Err(invalid(format!("dim must be 2 or 3 (got {dim})"))),
        };
        Ok(Config {
            scene: SceneConfig {
                dim,
                mass_mg: 10.0,
                particle_mass_kg: m,
                n_particles: 0,
                dx_m: 0.0,
                jitter: 0.05,
                seed: 1,
                start: StartShape::Block,
                pack_iterations: 0,
                cap_angle_deg: 90.0,
                count_scale: 1.0,
            },
            fluid: FluidConfig {
                rho0: 1000.0,
                c,
                gamma: 7,
                g: 9.8,
            },
            sph: SphConfig {
                kernel: crate::sph::kernel::KernelKind::Quintic,
                h,
                h_over_dx: 2.0,
                dt,
                adaptive_dt: false,
                cfl_sound: 0.25,
                cfl_force: 0.25,
                skin: 0.1,
                viscosity: crate::sph::viscosity::ViscosityKind::Artificial,
                alpha_visc: 0.1,
                beta_visc: 0.0,
                nu: 1e-6,
                nu_start: 0.0,
                nu_start_until_s: 0.0,
                density: crate::sph::density::DensityKind::Summation,
                delta: 0.0,
                shifting: 0.0,
                xsph: 0.0,
                thermostat_v: 0.0,
                thermostat_rate: 0.0,
                clamp_negative_pressure: false,
                exact_sums: true,
                lane_forces: false,
            },
            surface: SurfaceConfig {
                s_ff,
                s_fw,
                s_fn,
                profile: Profile::Thesis,
                core_ff: 0.0,
                core_fw: 0.0,
                fw_fixed_core: false,
                fw_support: 1.0,
                s_unit: SUnit::MmMgMs,
            },
            wall: WallConfig {
                enabled: true,
                layers: 3,
                below_m: 0.02,
                above_m: 2.0 * h,
                lateral_margin_m: 0.002,
                wet_rule: WetRule::Distance,
                wet_radius_dx: 1.2,
                wet_coverage: default_wet_coverage(),
                clamp_negative_pressure: true,
                pressure: crate::sph::wall::WallPressure::Summation,
                mass_ratio: 1.0,
                scaled_push: false,
                slip: false,
                jitter: 0.0,
                boundary_d: 0.0,
                boundary_r0_dx: 0.5,
                push_factor: 1.0,
                in_density: true,
            },
            run: RunConfig {
                t_end,
                t_gravity,
                gravity_ramp: 0.0,
                relax_s: 0.0,
                relax_tau_s: 0.0,
                sample_dt: if dim == 2 { 5e-3 } else { 1e-3 },
                max_compression: 0.2,
                domain_margin_m: 0.01,
                early_stop: false,
            },
            measure: MeasureConfig {
                method: crate::measure::Method::DropShape,
                bootstrap: 0,
                planes: 6,
                slab_width_dx: 1.5,
                angle_window: 0.1,
                status_threshold_mm_s: 5.0,
                status_window: 0.3,
                angles_in_timeseries: true,
            },
        })
    }

    /// This configuration without a wall: `wall.enabled = false` and every key only a wall
    /// reads — the rest of the `wall` section and the fluid–wall keys of `surface` (s_fw, s_fn,
    /// core_fw, fw_fixed_core, fw_support) — at [`Config::defaults`]' value. Runs that differ only in
    /// their wall are then one configuration, so a wall-free task's stored answer
    /// ([`crate::farm::answers`]) serves every wall variant of a parameter set.
    pub fn without_wall(&self) -> Config {
        let d = Config::defaults(self.scene.dim).expect("a configuration's dim is 2 or 3");
        let mut c = self.clone();
        c.wall = WallConfig {
            enabled: false,
            ..d.wall
        };
        c.surface.s_fw = d.surface.s_fw;
        c.surface.s_fn = d.surface.s_fn;
        c.surface.core_fw = d.surface.core_fw;
        c.surface.fw_fixed_core = d.surface.fw_fixed_core;
        c.surface.fw_support = d.surface.fw_support;
        c
    }

    /// This configuration with its wall wetted alike everywhere, s_fw = s_fn = `s`, and the
    /// keys that only tell wetted from dry wall particles (`wall.wet_rule`, `wet_radius_dx`,
    /// `wet_coverage`) at [`Config::defaults`]' value: with one strength for both, which
    /// particles are wet changes no force, so runs that differ only in those keys are one
    /// configuration (as [`Config::without_wall`]).
    pub fn with_uniform_wall(&self, s: f64) -> Config {
        let d = Config::defaults(self.scene.dim).expect("a configuration's dim is 2 or 3");
        let mut c = self.clone();
        c.surface.s_fw = s;
        c.surface.s_fn = s;
        c.wall.wet_rule = d.wall.wet_rule;
        c.wall.wet_radius_dx = d.wall.wet_radius_dx;
        c.wall.wet_coverage = d.wall.wet_coverage;
        c
    }

    /// Lattice spacing Δx (m).
    pub fn dx(&self) -> f64 {
        if self.scene.dx_m > 0.0 {
            self.scene.dx_m
        } else {
            self.sph.h / self.sph.h_over_dx
        }
    }

    /// Check every field once; the message names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_scene()?;
        self.validate_fluid()?;
        self.validate_sph()?;
        self.validate_surface()?;
        self.validate_wall()?;
        self.validate_run()?;
        self.validate_measure()
    }

    /// `scene.*`.
    fn validate_scene(&self) -> Result<(), ConfigError> {
        let s = &self.scene;
        if s.dim != 2 && s.dim != 3 {
            return Err(invalid(format!("scene.dim must be 2 or 3 (got {})", s.dim)));
        }
        positive("scene.mass_mg", s.mass_mg)?;
        positive("scene.particle_mass_kg", s.particle_mass_kg)?;
        non_negative("scene.dx_m", s.dx_m)?;
        if !(0.0..0.5).contains(&s.jitter) {
            return Err(invalid(format!(
                "scene.jitter must be in [0, 0.5) (got {})",
                s.jitter
            )));
        }
        if s.pack_iterations > 100_000 {
            return Err(invalid(format!(
                "scene.pack_iterations must be at most 100000 (got {})",
                s.pack_iterations
            )));
        }
        in_range("scene.cap_angle_deg", s.cap_angle_deg, 20.0, 160.0)?;
        if !(s.count_scale > 0.0 && s.count_scale <= 1000.0) {
            return Err(invalid(format!(
                "scene.count_scale must be in (0, 1000] (got {}): the factor on a mass's particle count",
                s.count_scale
            )));
        }
        Ok(())
    }

    /// `fluid.*`.
    fn validate_fluid(&self) -> Result<(), ConfigError> {
        positive("fluid.rho0", self.fluid.rho0)?;
        positive("fluid.c", self.fluid.c)?;
        if !(1..=15).contains(&self.fluid.gamma) {
            return Err(invalid(format!(
                "fluid.gamma must be in 1..=15 (got {})",
                self.fluid.gamma
            )));
        }
        finite("fluid.g", self.fluid.g)?;
        Ok(())
    }

    /// `sph.*`, the cores' fractions and the spacing against the support.
    fn validate_sph(&self) -> Result<(), ConfigError> {
        positive("sph.h", self.sph.h)?;
        if !(self.sph.h_over_dx >= 1.0 && self.sph.h_over_dx <= 6.0) {
            return Err(invalid(format!(
                "sph.h_over_dx must be in [1, 6] (got {}): the support h in lattice spacings",
                self.sph.h_over_dx
            )));
        }
        positive("sph.dt", self.sph.dt)?;
        for (n, v) in [
            ("sph.cfl_sound", self.sph.cfl_sound),
            ("sph.cfl_force", self.sph.cfl_force),
        ] {
            positive(n, v)?;
            if v > 1.0 {
                return Err(invalid(format!("{n} must be at most 1 (got {v})")));
            }
        }
        if self.sph.lane_forces
            && (self.sph.kernel != crate::sph::kernel::KernelKind::Quintic
                || self.surface.profile != crate::sph::pairwise::Profile::Thesis
                || self.surface.core_ff > 0.0)
        {
            return Err(invalid(
                "sph.lane_forces = true needs the thesis's numerics: sph.kernel = \"quintic\", surface.profile = \"thesis\" and no surface.core_ff",
            ));
        }
        non_negative("sph.alpha_visc", self.sph.alpha_visc)?;
        in_range("sph.skin", self.sph.skin, 0.0, 1.0)?;
        non_negative("sph.beta_visc", self.sph.beta_visc)?;
        positive("sph.nu", self.sph.nu)?;
        non_negative("sph.nu_start", self.sph.nu_start)?;
        non_negative("sph.nu_start_until_s", self.sph.nu_start_until_s)?;
        if self.sph.nu_start_until_s > 0.0 {
            if self.sph.viscosity != crate::sph::viscosity::ViscosityKind::Laminar {
                return Err(invalid(
                    "sph.nu_start_until_s needs sph.viscosity = \"laminar\" (ν is the laminar viscosity's)",
                ));
            }
            if self.sph.nu_start <= 0.0 {
                return Err(invalid(format!(
                    "sph.nu_start must be > 0 when sph.nu_start_until_s = {} starts with it",
                    self.sph.nu_start_until_s
                )));
            }
        }
        for (n, v, hi) in [
            ("sph.delta", self.sph.delta, 1.0),
            ("sph.shifting", self.sph.shifting, 1.0),
            ("sph.xsph", self.sph.xsph, 1.0),
            ("surface.core_ff", self.surface.core_ff, 0.9),
            ("surface.core_fw", self.surface.core_fw, 0.9),
        ] {
            in_range(n, v, 0.0, hi)?;
        }
        in_range("surface.fw_support", self.surface.fw_support, 0.25, 1.0)?;
        non_negative("sph.thermostat_v", self.sph.thermostat_v)?;
        non_negative("sph.thermostat_rate", self.sph.thermostat_rate)?;
        if self.sph.thermostat_v > 0.0 {
            if self.sph.thermostat_rate <= 0.0 {
                return Err(invalid(format!(
                    "sph.thermostat_rate must be > 0 when sph.thermostat_v = {} asks for a thermostat",
                    self.sph.thermostat_v
                )));
            }
            if self.sph.lane_forces {
                return Err(invalid(
                    "sph.thermostat_v > 0 needs sph.lane_forces = false: the lane form has no thermostat",
                ));
            }
        }
        if self.sph.delta > 0.0 && self.sph.density != crate::sph::density::DensityKind::Continuity
        {
            return Err(invalid(
                "sph.delta > 0 needs sph.density = \"continuity\": a summation density has nothing to diffuse",
            ));
        }
        let dx = self.dx();
        if dx > self.sph.h {
            return Err(invalid(format!(
                "scene.dx_m = {dx} must not exceed sph.h = {}",
                self.sph.h
            )));
        }
        Ok(())
    }

    /// `surface.*` strengths.
    fn validate_surface(&self) -> Result<(), ConfigError> {
        for (n, v) in [
            ("surface.s_ff", self.surface.s_ff),
            ("surface.s_fw", self.surface.s_fw),
            ("surface.s_fn", self.surface.s_fn),
        ] {
            finite(n, v)?;
        }
        Ok(())
    }

    /// `wall.*`, when the wall is on.
    fn validate_wall(&self) -> Result<(), ConfigError> {
        let dx = self.dx();
        let w = &self.wall;
        if w.enabled {
            if (w.layers as f64) * dx < self.sph.h * (1.0 - 1e-9) {
                return Err(invalid(format!(
                    "wall.layers = {} gives a wall {:.3e} m thick, thinner than h = {:.3e} m",
                    w.layers,
                    w.layers as f64 * dx,
                    self.sph.h
                )));
            }
            if w.layers > 64 {
                return Err(invalid(format!(
                    "wall.layers must be at most 64 (got {})",
                    w.layers
                )));
            }
            in_range("wall.mass_ratio", w.mass_ratio, 0.5, 2.0)?;
            in_range("wall.jitter", w.jitter, 0.0, 0.5)?;
            non_negative("wall.boundary_d", w.boundary_d)?;
            in_range("wall.boundary_r0_dx", w.boundary_r0_dx, 0.05, 2.0)?;
            in_range("wall.push_factor", w.push_factor, 0.0, 2.0)?;
            if !w.in_density && self.sph.density != crate::sph::density::DensityKind::Summation {
                return Err(invalid(
                    "wall.in_density = false needs sph.density = \"summation\": a continuity density has no wall sum to leave out",
                ));
            }
            non_negative("wall.below_m", w.below_m)?;
            non_negative("wall.above_m", w.above_m)?;
            non_negative("wall.lateral_margin_m", w.lateral_margin_m)?;
            positive("wall.wet_radius_dx", w.wet_radius_dx)?;
            in_range("wall.wet_coverage", w.wet_coverage, 0.05, 1.0)?;
            if w.wet_radius_dx * dx > self.sph.h {
                return Err(invalid(format!(
                    "wall.wet_radius_dx = {} reaches beyond h",
                    w.wet_radius_dx
                )));
            }
        }
        Ok(())
    }

    /// `run.*`.
    fn validate_run(&self) -> Result<(), ConfigError> {
        let r = &self.run;
        positive("run.t_end", r.t_end)?;
        non_negative("run.t_gravity", r.t_gravity)?;
        non_negative("run.gravity_ramp", r.gravity_ramp)?;
        non_negative("run.relax_s", r.relax_s)?;
        non_negative("run.relax_tau_s", r.relax_tau_s)?;
        if r.relax_s > 0.0 && r.relax_tau_s <= 0.0 {
            return Err(invalid(format!(
                "run.relax_tau_s must be > 0 when run.relax_s = {} damps the start",
                r.relax_s
            )));
        }
        positive("run.sample_dt", r.sample_dt)?;
        positive("run.max_compression", r.max_compression)?;
        positive("run.domain_margin_m", r.domain_margin_m)?;
        Ok(())
    }

    /// `measure.*`.
    fn validate_measure(&self) -> Result<(), ConfigError> {
        let m = &self.measure;
        positive("measure.slab_width_dx", m.slab_width_dx)?;
        positive("measure.status_threshold_mm_s", m.status_threshold_mm_s)?;
        for (n, v) in [
            ("measure.angle_window", m.angle_window),
            ("measure.status_window", m.status_window),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(invalid(format!("{n} must be in [0, 1] (got {v})")));
            }
        }
        if m.status_window <= 0.0 {
            return Err(invalid("measure.status_window must be > 0"));
        }
        Ok(())
    }

    /// Build the resolved configuration: the defaults for `dim`, overlaid by the TOML `file`
    /// (if any), then by `--set` overrides. `dim` may come from the file when not given.
    pub fn resolve(
        dim: Option<usize>,
        file: Option<&Path>,
        sets: &[String],
    ) -> Result<Self, ConfigError> {
        let text = match file {
            Some(path) => {
                let p = path.display().to_string();
                let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Read {
                    path: p.clone(),
                    source: e,
                })?;
                Some((p, text))
            }
            None => None,
        };
        Self::resolve_text(
            dim,
            text.as_ref().map(|(p, t)| (p.as_str(), t.as_str())),
            sets,
        )
    }

    /// [`Config::resolve`] with the file already read: `(its name, its text)` (a farm task
    /// carries the text, so a rank on another machine needs no copy of the file).
    pub fn resolve_text(
        dim: Option<usize>,
        file: Option<(&str, &str)>,
        sets: &[String],
    ) -> Result<Self, ConfigError> {
        let file_table = match file {
            Some((p, text)) => {
                let t: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Parse {
                    path: p.to_string(),
                    msg: e.message().to_string(),
                })?;
                Some(t)
            }
            None => None,
        };
        Self::resolve_table(dim, file_table, sets)
    }

    /// The base of a calibration given no `--config`: in 3D `data/start-3d.toml` (built in),
    /// the best point of the most recent committed calibration of all masses; in 2D the
    /// thesis's table 4.1. `sets` apply over it.
    pub fn calibration_start(dim: usize, sets: &[String]) -> Result<Self, ConfigError> {
        if dim != 3 {
            return Self::resolve_table(Some(dim), None, sets);
        }
        let t: toml::Table = toml::from_str(START_3D).map_err(|e| ConfigError::Parse {
            path: "data/start-3d.toml (built in)".into(),
            msg: e.message().to_string(),
        })?;
        Self::resolve_table(Some(3), Some(t), sets)
    }

    /// A configuration written by [`Config::to_toml`] (perhaps by an older version, without
    /// the keys added since), overlaid on the defaults as a file would be.
    pub fn from_toml_text(text: &str) -> Result<Self, ConfigError> {
        let t: toml::Table = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: "(text)".into(),
            msg: e.message().to_string(),
        })?;
        Self::resolve_table(None, Some(t), &[])
    }

    fn resolve_table(
        dim: Option<usize>,
        file_table: Option<toml::Table>,
        sets: &[String],
    ) -> Result<Self, ConfigError> {
        let file_dim = file_table
            .as_ref()
            .and_then(|t| t.get("scene"))
            .and_then(|s| s.get("dim"))
            .and_then(|d| d.as_integer());
        let dim = match (dim, file_dim) {
            (Some(d), Some(fd)) if d as i64 != fd => {
                return Err(invalid(format!(
                    "--dim {d} disagrees with scene.dim = {fd} in the config file"
                )));
            }
            (Some(d), _) => d,
            (None, Some(fd)) => fd as usize,
            (None, None) => {
                return Err(invalid(
                    "the dimension is not given: use --dim 2 or --dim 3",
                ));
            }
        };
        let defaults = Self::defaults(dim)?;
        let mut table = toml::Table::try_from(&defaults).expect("defaults serialise");
        if let Some(ft) = file_table {
            for (section, value) in ft {
                let Some(vt) = value.as_table() else {
                    return Err(invalid(format!("config: `{section}` must be a table")));
                };
                for (key, v) in vt {
                    set_key(&mut table, &format!("{section}.{key}"), v.clone())?;
                }
            }
        }
        for s in sets {
            let (key, raw) = s
                .split_once('=')
                .ok_or_else(|| invalid(format!("--set expects key=value (got `{s}`)")))?;
            set_key(&mut table, key.trim(), parse_value(raw.trim()))?;
        }
        let cfg: Config = match toml::Value::Table(table.clone()).try_into() {
            Ok(c) => c,
            Err(e) => {
                let e: toml::de::Error = e;
                return Err(invalid(match first_bad_key(&defaults, &table) {
                    Some((key, v, msg)) => format!("config: {key} = {v}: {msg}"),
                    None => format!("config: {}", e.message()),
                }));
            }
        };
        if cfg.scene.dim != dim {
            return Err(invalid("scene.dim cannot be changed with --set; use --dim"));
        }
        cfg.validate()?;
        Ok(cfg)
    }

    /// The resolved configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("config serialises")
    }
}

/// A `--set` value: TOML if it parses as TOML (numbers, booleans, quoted strings), else a string.
fn parse_value(raw: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

/// Set `section.key` in the table of defaults; unknown keys and wrong types are errors.
fn set_key(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), ConfigError> {
    let (section, field) = key.split_once('.').ok_or_else(|| {
        invalid(format!(
            "unknown key `{key}`: keys are section.field, e.g. sph.h"
        ))
    })?;
    let slot = table
        .get_mut(section)
        .and_then(|s| s.as_table_mut())
        .and_then(|s| s.get_mut(field))
        .ok_or_else(|| invalid(format!("unknown key `{key}`")))?;
    let value = match (&*slot, value) {
        (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (old, new) if std::mem::discriminant(old) == std::mem::discriminant(&new) => new,
        (old, new) => {
            return Err(invalid(format!(
                "`{key}` expects a {}, got {} `{new}`",
                old.type_str(),
                new.type_str()
            )));
        }
    };
    *slot = value;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_tables_and_valid() {
        let c2 = Config::defaults(2).unwrap();
        assert_eq!((c2.fluid.c, c2.sph.h, c2.sph.dt), (15.0, 0.0002, 1e-6));
        assert_eq!(
            (c2.surface.s_ff, c2.surface.s_fw, c2.surface.s_fn),
            (0.43, 0.47, 0.32)
        );
        let c3 = Config::defaults(3).unwrap();
        assert_eq!(
            (c3.fluid.c, c3.sph.h, c3.sph.dt, c3.run.t_gravity),
            (8.0, 0.0004, 1e-5, 0.05)
        );
        assert_eq!(c3.scene.particle_mass_kg, 7.65031e-9);
        c2.validate().unwrap();
        c3.validate().unwrap();
        assert!(Config::defaults(4).is_err());
    }

    /// Two sets that differ only in their wall are one set without it, and only in their wet
    /// rule one set on a uniform wall; a key outside those stays the set's own.
    #[test]
    fn a_set_without_its_wall_forgets_every_wall_key() {
        let sets = |s: &[&str]| {
            let s: Vec<String> = s.iter().map(|x| x.to_string()).collect();
            Config::resolve(Some(3), None, &s).unwrap()
        };
        let a = sets(&["fluid.c=12"]);
        let b = sets(&[
            "fluid.c=12",
            "wall.layers=5",
            "wall.wet_rule=coverage",
            "wall.wet_coverage=0.8",
            "wall.slip=true",
            "surface.s_fw=0.02",
            "surface.s_fn=0.01",
            "surface.core_fw=0.3",
            "surface.fw_fixed_core=true",
            "surface.fw_support=0.6",
        ]);
        assert_ne!(a, b);
        assert_eq!(a.without_wall(), b.without_wall());
        assert!(!b.without_wall().wall.enabled);
        assert_eq!(a.without_wall().fluid.c, 12.0);
        b.without_wall().validate().unwrap();
        let (ua, ub) = (a.with_uniform_wall(0.03), b.with_uniform_wall(0.03));
        assert_eq!((ub.surface.s_fw, ub.surface.s_fn), (0.03, 0.03));
        assert_eq!(ub.wall.wet_rule, ua.wall.wet_rule);
        assert_eq!(ub.wall.wet_coverage, ua.wall.wet_coverage);
        // the wall's other keys still tell the two apart
        assert_ne!(ua, ub);
        assert_eq!(ub.wall.layers, 5);
    }

    #[test]
    fn set_overrides_and_rejects() {
        let c = Config::resolve(
            Some(3),
            None,
            &["fluid.c=10".into(), "surface.profile=tartakovsky".into()],
        )
        .unwrap();
        assert_eq!(c.fluid.c, 10.0);
        assert_eq!(c.surface.profile, Profile::Tartakovsky);
        let e = Config::resolve(Some(3), None, &["sph.nope=1".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown key `sph.nope`"), "{e}");
        let e = Config::resolve(Some(3), None, &["sph.h=abc".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("sph.h") && e.contains("float"), "{e}");
        let e = Config::resolve(Some(3), None, &["sph.h=-1".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("sph.h"), "{e}");
        let e = Config::resolve(Some(2), None, &["surface.s_unit=furlongs".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("furlongs"), "{e}");
        let e = Config::resolve(Some(3), None, &["wall.mass_ratio=3".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("wall.mass_ratio") && e.contains("[0.5, 2]"),
            "{e}"
        );
        let e = Config::resolve(Some(3), None, &["wall.jitter=0.6".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("wall.jitter") && e.contains("[0, 0.5]"), "{e}");
        for (set, key) in [
            ("wall.boundary_d=-1", "wall.boundary_d"),
            ("wall.boundary_r0_dx=0", "wall.boundary_r0_dx"),
            ("wall.push_factor=3", "wall.push_factor"),
        ] {
            let e = Config::resolve(Some(3), None, &[set.into()])
                .unwrap_err()
                .to_string();
            assert!(e.contains(key), "{set}: {e}");
        }
        for (sets, want) in [
            (
                &["sph.thermostat_v=-0.1"][..],
                "sph.thermostat_v must be ≥ 0",
            ),
            (
                &["sph.thermostat_v=0.01"][..],
                "sph.thermostat_rate must be > 0 when sph.thermostat_v = 0.01",
            ),
            (
                &["sph.thermostat_v=0.01", "sph.thermostat_rate=-1"][..],
                "sph.thermostat_rate must be ≥ 0",
            ),
            (
                &[
                    "sph.thermostat_v=0.01",
                    "sph.thermostat_rate=100",
                    "sph.lane_forces=true",
                ][..],
                "sph.thermostat_v > 0 needs sph.lane_forces = false",
            ),
        ] {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let e = Config::resolve(Some(3), None, &sets)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{sets:?}: {e}");
        }
        let e = Config::resolve(Some(3), None, &["run.relax_s=0.005".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("run.relax_tau_s must be > 0"), "{e}");
        for (set, want) in [
            (
                "scene.cap_angle_deg=10",
                "scene.cap_angle_deg must be in [20, 160]",
            ),
            (
                "scene.cap_angle_deg=170",
                "scene.cap_angle_deg must be in [20, 160]",
            ),
            (
                "scene.count_scale=0",
                "scene.count_scale must be in (0, 1000]",
            ),
            (
                "scene.count_scale=nan",
                "scene.count_scale must be in (0, 1000]",
            ),
            (
                "scene.pack_iterations=200000",
                "scene.pack_iterations must be at most 100000",
            ),
            (
                "scene.pack_iterations=-1",
                "scene.pack_iterations = -1: invalid value",
            ),
            (
                "wall.wet_coverage=0",
                "wall.wet_coverage must be in [0.05, 1]",
            ),
            (
                "wall.wet_coverage=1.5",
                "wall.wet_coverage must be in [0.05, 1]",
            ),
            (
                "surface.fw_support=0.2",
                "surface.fw_support must be in [0.25, 1]",
            ),
            (
                "surface.fw_support=1.5",
                "surface.fw_support must be in [0.25, 1]",
            ),
        ] {
            let e = Config::resolve(Some(3), None, &[set.into()])
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{set}: {e}");
        }
        let e = Config::resolve(Some(3), None, &["scene.start=sphere".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("sphere"), "{e}");
        // the lane form of the forces is the thesis's numerics' only
        for other in [
            "sph.kernel=wendland-c2",
            "surface.profile=tartakovsky",
            "surface.core_ff=0.3",
        ] {
            let sets = ["sph.lane_forces=true".to_string(), other.to_string()];
            let e = Config::resolve(Some(3), None, &sets)
                .unwrap_err()
                .to_string();
            assert!(e.contains("sph.lane_forces"), "{other}: {e}");
        }
        assert!(Config::resolve(Some(3), None, &["sph.lane_forces=true".into()]).is_ok());
        assert!(Config::resolve(None, None, &[]).is_err());
    }

    #[test]
    fn resolved_config_round_trips_through_a_file() {
        let c = Config::resolve(Some(2), None, &["sph.alpha_visc=0.3".into()]).unwrap();
        let dir = std::env::temp_dir().join(format!("dropcal-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("c.toml");
        std::fs::write(&f, c.to_toml()).unwrap();
        let back = Config::resolve(None, Some(&f), &[]).unwrap();
        assert_eq!(back, c);
        std::fs::write(&f, "[sph]\nh = 'x'\n").unwrap();
        assert!(Config::resolve(Some(2), Some(&f), &[]).is_err());
        std::fs::write(&f, "[sph\n").unwrap();
        let e = Config::resolve(Some(2), Some(&f), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("malformed config"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
