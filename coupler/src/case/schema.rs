// SPDX-License-Identifier: GPL-3.0-or-later
//! The case file's sections. Every struct refuses unknown keys; defaults are documented here.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    pub case: CaseMeta,
    pub fluid: FluidSpec,
    pub dem: DemSpec,
    pub coupling: CouplingSpec,
    #[serde(default)]
    pub void_fraction: VoidFractionSpec,
    /// The effects to simulate, CFDEM's forceModels: nothing unlisted is computed.
    #[serde(default)]
    pub forces: Vec<ForceSpec>,
    #[serde(default)]
    pub output: OutputSpec,
    /// Multi-sphere particles: one template per LIGGGHTS multisphere type. Absent: spheres only
    /// (no clump arrays, no clump work).
    #[serde(default)]
    pub clumps: Option<ClumpsSpec>,
    /// A tutorial's reference check, run after the case (`tandem run` prints its verdict).
    #[serde(default)]
    pub check: Option<CheckSpec>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CheckSpec {
    /// One sphere from rest: compare with m dv/dt = (rho_p - rho_f) V g - F_drag(v).
    Settling { particle_density: f64, particle_diameter: f64 },
    /// Pressure drop across a bed against Ergun and the drag law's published form below minimum
    /// fluidisation, against the buoyant bed weight per area above it; `native_pressure_probes`
    /// (optional) is native CFDEM's OpenFOAM probes file of p for the same case and drag law.
    PackedBed {
        particle_density: f64,
        bed_radius: f64,
        #[serde(default)]
        native_pressure_probes: Option<PathBuf>,
    },
    /// One clump from rest: compare with (m + Cvm rho V) dv/dt = (m - rho V) g - F(v) for the
    /// case's drag law at the clump's orientation.
    ClumpSettling { particle_density: f64 },
    /// A spout-fluid bed (tutorials/spoutFluidBed): stability bounds on the whole run, and the
    /// time-averaged vertical particle velocity across the width at one height.
    SpoutBed(SpoutBedCheck),
}

/// The spout-fluid bed's check (`kind = "spout_bed"`). Gravity is along -z, the width along x.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpoutBedCheck {
    /// Height of the velocity profile above the bottom, m.
    pub height: f64,
    /// Thickness of the slab around `height` whose sphere centres are sampled, m.
    pub band: f64,
    /// Bins across the width (the fluid mesh's x range).
    pub bins: usize,
    /// Snapshots before this time (s) are start-up and left out of the average.
    pub average_from: f64,
    /// Snapshots after this time (s) are left out too (runs compared over the same window);
    /// default: up to the last.
    #[serde(default)]
    pub average_until: Option<f64>,
    /// The spout's inlet velocity, m/s: no particle may be faster.
    pub jet_speed: f64,
    /// The measured peak of the averaged profile, m/s: a row within 15 % when given.
    #[serde(default)]
    pub measured_peak: Option<f64>,
    /// The seed's simulated peak, m/s: printed beside ours, not compared.
    #[serde(default)]
    pub seed_peak: Option<f64>,
    /// Times (s) of the particle snapshots drawn as PNG (the nearest written ones); default: the
    /// first, the one at `average_from` and the last.
    #[serde(default)]
    pub snapshots: Vec<f64>,
    /// How the profile's time average weighs the snapshots (default: by sphere samples).
    #[serde(default)]
    pub weighting: ProfileWeighting,
    /// Sample only the sphere centres within this distance (m) of the front plate (the y-min
    /// face), as a camera looking through it sees the bed; default: the whole depth.
    #[serde(default)]
    pub front_layer: Option<f64>,
}

/// The weights of a time-averaged particle velocity per bin (Boyce et al. 2013 show the two
/// differ in a bubbling bed, and which one a measurement gives depends on the technique).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ProfileWeighting {
    /// Every sphere sample weighs the same: the mean over all samples in the bin (as particle
    /// tracking, PEPT or MR average). Dense, slow moments weigh more than dilute, fast ones.
    #[default]
    Particles,
    /// Every snapshot in which the bin holds a sphere weighs the same: the mean over snapshots
    /// of each snapshot's bin mean (as PIV averages its frames' interrogation-window velocities).
    Frames,
}

impl ProfileWeighting {
    /// The other weighting (reported beside a check's own).
    pub fn other(self) -> ProfileWeighting {
        match self {
            ProfileWeighting::Particles => ProfileWeighting::Frames,
            ProfileWeighting::Frames => ProfileWeighting::Particles,
        }
    }

    /// "by samples" / "by snapshots", for column headers and titles.
    pub fn short(self) -> &'static str {
        match self {
            ProfileWeighting::Particles => "by samples",
            ProfileWeighting::Frames => "by snapshots",
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            ProfileWeighting::Particles => "weighted by sphere samples",
            ProfileWeighting::Frames => "weighted by snapshots (each snapshot's bin mean alike, as PIV)",
        }
    }
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseMeta {
    pub name: String,
    #[serde(default)]
    pub description: String,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// OpenFOAM case directory (copied into the run directory; the original is never modified).
    pub case_dir: PathBuf,
    /// Fluid density, kg/m^3 (the solver works with kinematic pressure).
    pub rho: f64,
    /// CFD time step, s: when given, written into the run copy's system/controlDict (deltaT),
    /// so a study can vary the coupling interval and the CFD step together.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Factor on the number of cells of every block of the fluid case's blockMeshDict along each
    /// axis (rounded to whole cells), applied to the run's copy before blockMesh runs: a study
    /// knob for mesh refinement. Only for a case meshed by tandem (no polyMesh of its own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh_refinement: Option<f64>,
    /// MPI ranks OpenFOAM runs on: the run copy is decomposed (decomposePar, with the case's
    /// system/decomposeParDict, whose numberOfSubdomains must equal this, or one tandem writes:
    /// `simple`, the ranks along the mesh's longest axis), `mpirun -np ranks tandemPisoFoam
    /// -parallel` runs with a channel per rank, and reconstructPar rebuilds the time directories
    /// at the end. 1: serial.
    #[serde(default = "one_rank")]
    pub ranks: usize,
    /// An Open MPI hostfile for the ranks (`--hostfile`; relative to the case file): ranks on
    /// other hosts reach tandem over `coupling.transport = "tcp://..."`. None: all on this host.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hostfile: Option<PathBuf>,
}

fn default_max_spheres() -> usize {
    1 << 20
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DemSpec {
    /// LIGGGHTS input script; its directory is copied into the run directory and run there.
    pub script: PathBuf,
    /// Rows reserved in the DEM channel (pages are only backed when used), for the spheres of
    /// the script's templates (`clumps.resolution` > 1 scales it by its factor).
    #[serde(default = "default_max_spheres")]
    pub max_spheres: usize,
    /// A script LIGGGHTS runs on its own before the coupled run, in the same directory (CFDEM's
    /// in.liggghts_init: insert and settle, write a restart the coupled script reads).
    #[serde(default)]
    pub init_script: Option<PathBuf>,
    /// LIGGGHTS commands run during the coupled run (CFDEM's liggghtsCommands).
    #[serde(default)]
    pub commands: Vec<DemCommand>,
    /// The coupled script with its box and atoms read from a LIGGGHTS restart instead of created,
    /// for `tandem run --resume` (CFDEM's in.liggghts_restart); `$RESTART` in it is replaced by the
    /// restart file. Default: derived from `script` (see the README, "Resuming a run").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resume_script: Option<PathBuf>,
    /// How each coupling interval is run: "full" (`run N post no`: setup every interval, no
    /// force lag) or "fast" (`run N pre no post no` with the half-kick lag compensated by the
    /// bridge; spheres only, not with implicit_particle).
    #[serde(default)]
    pub run_style: RunStyle,
    /// MPI ranks LIGGGHTS runs on (`mpirun -np ranks liggghts-bridge ...`), each serving its own
    /// spheres through a channel of its own; the script's `processors` grid must fit. 1: serial
    /// (the script's grid is then rewritten to 1 1 1).
    #[serde(default = "one_rank")]
    pub ranks: usize,
    /// As `fluid.hostfile`, for the LIGGGHTS ranks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hostfile: Option<PathBuf>,
}

fn one_rank() -> usize {
    1
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum RunStyle {
    #[default]
    Full,
    Fast,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DemCommand {
    pub command: String,
    /// After every this many coupling steps (0: never).
    #[serde(default)]
    pub every: u64,
    /// After the last coupling step.
    #[serde(default)]
    pub at_end: bool,
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
pub enum ModelType {
    /// -eps grad p in the fluid; particles need pressure-gradient and viscous forces.
    A,
    /// -grad p in the fluid; particles need buoyancy; drag divided by eps.
    B,
    /// B with the full pressure gradient on the particles.
    Bfull,
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Momentum {
    /// Ksl and Us to the fluid, -Ksl/rho (U - Us) treated implicitly in U.
    Implicit,
    /// The whole particle force to the fluid as an explicit source.
    Explicit,
    /// Fluid side as `Implicit`; the DEM integrates the drag itself every DEM step from each
    /// sphere's coefficient K and fluid velocity uf (F = K (uf - v), LIGGGHTS'
    /// `fix couple/cfd/force/implicit`, CFDEM's implForceDEM); all other forces arrive as the
    /// explicit per-sphere force, held over the coupling interval.
    ImplicitParticle,
}

impl Momentum {
    /// Whether the fluid gets the drag through Ksl and Us.
    pub fn fluid_implicit(self) -> bool {
        matches!(self, Momentum::Implicit | Momentum::ImplicitParticle)
    }
}

fn default_model_type() -> ModelType {
    ModelType::B
}
fn default_momentum() -> Momentum {
    Momentum::Implicit
}
/// No cap unless asked: CFDEM implicitCouple's default KslLimit (1e10 kg/(m^3 s)) is never
/// reached in practice, and a cap needs the explicit-source array in the fluid channel.
fn default_ksl_limit() -> f64 {
    f64::INFINITY
}

/// JSON has no infinity (serde_json writes `null`, which does not read back as a number), so an
/// unbounded limit is written as the string "inf"; TOML's own `inf` and a number read as before.
mod float_or_inf {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(value: &f64, out: S) -> Result<S::Ok, S::Error> {
        if value.is_infinite() && *value > 0.0 {
            out.serialize_str("inf")
        } else {
            out.serialize_f64(*value)
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Written {
        Number(f64),
        Word(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(input: D) -> Result<f64, D::Error> {
        match Written::deserialize(input)? {
            Written::Number(x) => Ok(x),
            Written::Word(w) if w == "inf" => Ok(f64::INFINITY),
            Written::Word(w) => Err(serde::de::Error::custom(format!("expected a number or \"inf\", got \"{w}\""))),
        }
    }
}

/// CFDEM's `useDDTvoidfraction` words, with names that say what they do.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DdtVoidfraction {
    #[default]
    Off,
    /// fvc::ddt(eps) of the coupler's eps (CFDEM "b").
    TimeDerivative,
    /// div(Us (1 - eps)), the particle-phase flux (CFDEM "a"); needs Us (implicit momentum).
    ParticleFlux,
}

impl<'de> Deserialize<'de> for DdtVoidfraction {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Bool(bool),
            Word(String),
        }
        match Raw::deserialize(d)? {
            Raw::Bool(false) => Ok(DdtVoidfraction::Off),
            Raw::Bool(true) => Ok(DdtVoidfraction::TimeDerivative),
            Raw::Word(w) => match w.as_str() {
                "off" => Ok(DdtVoidfraction::Off),
                "time_derivative" => Ok(DdtVoidfraction::TimeDerivative),
                "particle_flux" => Ok(DdtVoidfraction::ParticleFlux),
                other => Err(serde::de::Error::custom(format!(
                    "unknown value '{other}', expected \"off\", \"time_derivative\" or \"particle_flux\" (or true/false)"
                ))),
            },
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ParticleLossPolicy {
    /// Stop at the first sphere outside the mesh or lost from the DEM.
    #[default]
    Fail,
    /// Warn at the first occurrence of each kind, count them in series.csv, and go on.
    Warn,
}

/// How the fluid velocity at a sphere is taken from the cell values.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// The cells' values, weighted as the void-fraction model spread the sphere's volume (for
    /// "centre": the value of the cell holding the centre). Conserves momentum exactly.
    #[default]
    Cell,
    /// Linear reconstruction from the centre cell's Gauss gradient, limited to the range of the
    /// cell and its face neighbours; the difference to the cell-weighted value goes to the fluid
    /// as an explicit source, so momentum stays conserved.
    Linear,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    /// DEM steps per CFD step: interval * dt_DEM must equal dt_CFD.
    pub interval: u64,
    /// Simulated end time, s.
    pub end_time: f64,
    #[serde(default = "default_model_type")]
    pub model_type: ModelType,
    #[serde(default = "default_momentum")]
    pub momentum: Momentum,
    /// Upper bound on a cell's implicit coefficient Ksl, kg/(m^3 s) (CFDEM implicitCouple's
    /// KslLimit; default: no cap, CFDEM's 1e10 must be set explicitly). The capped part of the drag goes to the fluid as
    /// an explicit source, so momentum stays conserved. Ignored with `momentum = "explicit"`.
    #[serde(default = "default_ksl_limit", with = "float_or_inf")]
    pub ksl_limit: f64,
    /// Fluid velocity at the spheres for the drag: "cell" or "linear".
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Cells whose solid fraction 1 - eps is below this get Ksl = 0 and their drag as an explicit
    /// source (CFDEM implicitCouple's minAlphaP; CFDEM's default is 1e-15, practically 0).
    #[serde(default)]
    pub min_solid_fraction: f64,
    /// d(eps)/dt in the continuity equation (a known source of instability; off by default):
    /// "off", "time_derivative" (CFDEM `useDDTvoidfraction b`) or "particle_flux" (CFDEM `a`:
    /// div(Us (1 - eps))); `true`/`false` are read as "time_derivative"/"off".
    #[serde(default)]
    pub ddt_voidfraction: DdtVoidfraction,
    /// Whether the fluid is solved (CFDEM `solveFlow`): with false the fluid keeps its initial
    /// state, time still advances and is written, void fraction and forces are still computed.
    #[serde(default = "default_true")]
    pub solve_flow: bool,
    /// Longest wait for a peer's reply, s; a peer silent for longer is reported hung and stopped.
    /// Default: none fixed; a peer is hung when silent for 10 x its slowest step so far, at least
    /// 5 s (start-up and the first step have `startup_timeout_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timeout_s: Option<f64>,
    /// What a sphere that leaves the fluid mesh, is created outside it, or disappears from the DEM
    /// does to the run: "fail" (stop at the first one, naming ids, positions and time) or "warn"
    /// (warn at the first occurrence of each kind and count them in series.csv).
    #[serde(default)]
    pub on_particle_loss: ParticleLossPolicy,
    /// Longest wait for a peer to start (its HELLO): LIGGGHTS runs the script's own setup first,
    /// which may pour and settle a bed.
    #[serde(default = "default_startup_timeout")]
    pub startup_timeout_s: f64,
    /// How the two codes take turns: "auto" (the default: "overlapped" when the machine has a
    /// core for every rank of both codes, else "sequential"), "sequential" (DEM interval,
    /// coupling, CFD step, as CFDEM),
    /// "overlapped" (the same data flow, with the DEM's next interval started beside the CFD
    /// step, which does not feed it: the sequential results, bit for bit, both codes busy at
    /// once), or "concurrent" (the DEM's next interval beside the CFD step, with the fluid fed
    /// by the particles of one coupling interval before; see the README for its measured cost).
    #[serde(default)]
    pub scheme: Scheme,
    /// The fluid velocity at a sphere with or without the sphere's own disturbance: "off" (the
    /// default: the cells' values, as CFDEM), or "transient_stokeslet": a sphere alone in its
    /// cells gets the undisturbed velocity, its own past momentum feedback subtracted as the
    /// fluid solver's impulse response (see `self_induced/`), and eps = 1 (no other particle's
    /// volume); for cells under ~5 particle diameters. Spheres sharing a cell keep the cells'
    /// values (the bed laws are written for them). Not with clumps.
    #[serde(default)]
    pub self_induced: SelfInduced,
    /// How the peers reach the coupler: "shm" (shared memory, the default: peers on this host),
    /// "tcp" (the same layout over TCP on loopback, an ephemeral port) or "tcp://HOST:PORT" (the
    /// address to listen on, e.g. "tcp://0.0.0.0:5000" for peers on other hosts); for both peers,
    /// or per peer as `{ fluid = "...", dem = "..." }` (an absent peer uses "shm").
    #[serde(default, skip_serializing_if = "TransportSpec::is_default")]
    pub transport: TransportSpec,
    /// Threads of tandem's own coupling step: "auto" (the default: the cores that no code's rank
    /// polls on while the step runs, see [`CouplerThreads::resolve`]) or a count >= 1. The
    /// results are the same bits with any count.
    #[serde(default, skip_serializing_if = "CouplerThreads::is_auto")]
    pub threads: CouplerThreads,
}

/// `coupling.threads`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CouplerThreads {
    #[default]
    Auto,
    Count(usize),
}

impl CouplerThreads {
    fn is_auto(&self) -> bool {
        *self == CouplerThreads::Auto
    }

    /// The count for a run whose codes have `ranks` ranks each on a machine of `cores` cores.
    /// While the coupling step runs, each code's first rank sleeps on its channel and its other
    /// ranks wait in MPI, which polls (yielding, but busy): "auto" takes the cores those polling
    /// ranks leave, at least one.
    pub fn resolve(self, ranks: &[usize], cores: usize) -> usize {
        match self {
            CouplerThreads::Count(n) => n,
            CouplerThreads::Auto => cores.saturating_sub(Self::polling(ranks)).max(1),
        }
    }

    /// The codes' ranks that poll in MPI during the coupling step: all but each code's first.
    pub fn polling(ranks: &[usize]) -> usize {
        ranks.iter().map(|r| r.saturating_sub(1)).sum()
    }
}

impl Serialize for CouplerThreads {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            CouplerThreads::Auto => s.serialize_str("auto"),
            CouplerThreads::Count(n) => s.serialize_u64(*n as u64),
        }
    }
}

impl<'de> Deserialize<'de> for CouplerThreads {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Count(i64),
            Word(String),
        }
        let bad = |got: String| serde::de::Error::custom(format!("expected \"auto\" or a number of threads >= 1, got {got}"));
        match Raw::deserialize(d).map_err(|_| bad("another kind of value".into()))? {
            Raw::Count(n) if n >= 1 => Ok(CouplerThreads::Count(n as usize)),
            Raw::Count(n) => Err(bad(n.to_string())),
            Raw::Word(w) if w == "auto" => Ok(CouplerThreads::Auto),
            Raw::Word(w) => Err(bad(format!("\"{w}\""))),
        }
    }
}

/// `coupling.transport`: one channel kind for both peers or one per peer.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Eq)]
#[serde(untagged)]
pub enum TransportSpec {
    Both(String),
    PerPeer {
        #[serde(default = "default_transport")]
        fluid: String,
        #[serde(default = "default_transport")]
        dem: String,
    },
}

fn default_transport() -> String {
    "shm".into()
}

impl Default for TransportSpec {
    fn default() -> Self {
        TransportSpec::Both(default_transport())
    }
}

/// What one peer's channel is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Transport {
    Shm,
    /// Listen on this `host:port`.
    Tcp(String),
}

impl TransportSpec {
    fn is_default(&self) -> bool {
        *self == TransportSpec::default()
    }

    fn text(&self, fluid: bool) -> &str {
        match self {
            TransportSpec::Both(t) => t,
            TransportSpec::PerPeer { fluid: f, dem } => if fluid { f } else { dem },
        }
    }

    /// The fluid's (`fluid` true) or the DEM's channel, or what is wrong with its value.
    pub fn for_peer(&self, fluid: bool) -> Result<Transport, String> {
        let t = self.text(fluid);
        match t {
            "shm" => Ok(Transport::Shm),
            "tcp" => Ok(Transport::Tcp("127.0.0.1:0".into())),
            _ => match t.strip_prefix("tcp://") {
                Some(addr) if addr.rsplit_once(':').is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok()) => Ok(Transport::Tcp(addr.into())),
                _ => Err(format!("expected \"shm\", \"tcp\" or \"tcp://HOST:PORT\" (PORT a number up to 65535, 0 = any), got \"{t}\"")),
            },
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// "overlapped" when a core is free for each rank of both codes, else "sequential".
    #[default]
    Auto,
    Sequential,
    Concurrent,
    Overlapped,
}

impl Scheme {
    /// The case-file word.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Auto => "auto",
            Scheme::Sequential => "sequential",
            Scheme::Concurrent => "concurrent",
            Scheme::Overlapped => "overlapped",
        }
    }

    /// The scheme a run uses with `ranks` (both codes') on `cores`.
    pub fn resolve(self, ranks: usize, cores: usize) -> Scheme {
        match self {
            Scheme::Auto if ranks <= cores => Scheme::Overlapped,
            Scheme::Auto => Scheme::Sequential,
            s => s,
        }
    }
}

/// What the drag sees of a sphere's own disturbance of the fluid.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum SelfInduced {
    #[default]
    Off,
    /// Evrard et al. (2024): subtract the sum of transient Stokeslets of the sphere's own
    /// feedback, with the solver's discrete impulse response as the near field.
    TransientStokeslet,
}

fn default_startup_timeout() -> f64 {
    600.0
}

fn default_vf_model() -> String {
    "centre".into()
}
fn default_vf_min() -> f64 {
    0.1
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VoidFractionSpec {
    /// "centre" (the whole sphere in the cell of its centre).
    #[serde(default = "default_vf_model")]
    pub model: String,
    /// Lower bound on eps; cells below it are clamped and counted.
    #[serde(default = "default_vf_min")]
    pub min: f64,
}

impl Default for VoidFractionSpec {
    fn default() -> Self {
        VoidFractionSpec { model: default_vf_model(), min: default_vf_min() }
    }
}

/// One force model: `model = "<name>"` plus that model's own parameters (checked by the model).
#[derive(Debug, Clone, Deserialize, Serialize)]
pub struct ForceSpec {
    pub model: String,
    #[serde(flatten)]
    pub params: BTreeMap<String, toml::Value>,
}

fn default_shading_resolution() -> usize {
    crate::clumps::table::DEFAULT_RESOLUTION
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpsSpec {
    /// One entry per multisphere type of the LIGGGHTS script (its `particletemplate/multisphere
    /// ... type T`). Empty (the default): the templates the script defines are read from it.
    #[serde(default)]
    pub templates: Vec<ClumpTemplateSpec>,
    /// Directions per cube face edge of the precomputed shading table (the default 65 keeps the
    /// RMS error of a_sh near 1e-3 and of phi_perp near 0.1 %; the error falls about linearly with
    /// the node spacing because the projected areas have kinks).
    #[serde(default = "default_shading_resolution")]
    pub shading_resolution: usize,
    /// Spheres per clump times this factor: every template (a line or a ring of equal spheres)
    /// is rebuilt with round(n x factor) spheres of its radius in the run copy (see
    /// clumps::resolution); None (the default) keeps the script's templates.
    #[serde(default)]
    pub resolution: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpTemplateSpec {
    /// The multisphere type (1, 2, ...).
    #[serde(rename = "type")]
    pub kind: u32,
    /// Template file, relative to the case file: `x y z r` per sphere (tandem's format or a
    /// LIGGGHTS `.multisphere` file), body frame.
    pub file: PathBuf,
    /// Factor applied to positions and radii (LIGGGHTS' `scale`).
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Monitor {
    /// Mean particle velocity (x, y, z), m/s.
    ParticleMeanVelocity,
    /// Mean particle position (x, y, z), m.
    ParticleMeanPosition,
    /// Number of spheres.
    ParticleCount,
    /// Largest sphere speed, m/s.
    ParticleMaxSpeed,
    /// Sum of fluid forces on all particles (x, y, z), N.
    FluidForceTotal,
    /// Smallest and volume-mean fluid fraction.
    VoidFraction,
    /// Per listed force other than the drag, the drag, and the weight: |F| summed over the
    /// spheres, N (what `tandem scene --probe` compares; costs a pass per force).
    ForceMagnitudes,
}

fn default_vtk_every() -> u64 {
    10
}
fn default_true() -> bool {
    true
}
fn default_monitors() -> Vec<Monitor> {
    vec![Monitor::ParticleCount, Monitor::ParticleMeanVelocity, Monitor::ParticleMeanPosition]
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Particle VTK file every this many coupling steps (0: only the last).
    #[serde(default = "default_vtk_every")]
    pub particle_vtk_every: u64,
    /// Convert the fluid time directories to VTK (foamToVTK) at the end.
    #[serde(default = "default_true")]
    pub fluid_vtk: bool,
    #[serde(default = "default_monitors")]
    pub monitors: Vec<Monitor>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec { particle_vtk_every: default_vtk_every(), fluid_vtk: true, monitors: default_monitors() }
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Serialize, Deserialize)]
    struct Limit {
        #[serde(with = "super::float_or_inf")]
        x: f64,
    }

    #[test]
    fn auto_threads_are_the_cores_no_polling_rank_takes() {
        use super::CouplerThreads::*;
        assert_eq!(Auto.resolve(&[1, 1], 2), 2, "serial codes sleep on their channels");
        assert_eq!(Auto.resolve(&[2, 1], 2), 1);
        assert_eq!(Auto.resolve(&[2, 2], 2), 1, "at least one");
        assert_eq!(Auto.resolve(&[4, 2], 16), 12);
        assert_eq!(Count(3).resolve(&[2, 2], 2), 3);
        #[derive(Deserialize)]
        struct T {
            threads: super::CouplerThreads,
        }
        let read = |v: &str| toml::from_str::<T>(&format!("threads = {v}")).map(|t| t.threads);
        assert_eq!(read("\"auto\"").unwrap(), Auto);
        assert_eq!(read("2").unwrap(), Count(2));
        for (bad, says) in [("0", "got 0"), ("\"all\"", "got \"all\""), ("1.5", "another kind")] {
            let e = read(bad).unwrap_err().to_string();
            assert!(e.contains("expected \"auto\" or a number of threads >= 1") && e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn auto_overlaps_only_where_every_rank_has_a_core() {
        use super::Scheme::*;
        assert_eq!(Auto.resolve(2, 2), Overlapped);
        assert_eq!(Auto.resolve(3, 2), Sequential);
        assert_eq!(Sequential.resolve(2, 8), Sequential);
        assert_eq!(Concurrent.resolve(4, 2), Concurrent);
        for s in [Auto, Sequential, Concurrent, Overlapped] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.name(), "the case-file word");
        }
    }

    #[test]
    fn an_unbounded_limit_reads_back_from_json_and_toml() {
        for x in [f64::INFINITY, 1e10, 0.5] {
            let json = serde_json::to_string(&Limit { x }).unwrap();
            let back: Limit = serde_json::from_str(&json).unwrap();
            assert_eq!(back.x, x, "{json}");
        }
        let from_toml: Limit = toml::from_str("x = inf").unwrap();
        assert!(from_toml.x.is_infinite());
        assert!(serde_json::from_str::<Limit>(r#"{"x":"lots"}"#).is_err());
    }

    /// `coupling.transport` as a string for both peers or a table per peer (an absent peer is
    /// "shm"); "tcp" is loopback on an ephemeral port.
    #[test]
    fn transport_for_both_or_per_peer() {
        use super::{Transport, TransportSpec};
        #[derive(Deserialize)]
        struct C {
            #[serde(default)]
            transport: TransportSpec,
        }
        let t = |s: &str| toml::from_str::<C>(s).unwrap().transport;
        assert_eq!(t("").for_peer(true), Ok(Transport::Shm));
        let both = t("transport = \"tcp\"");
        assert_eq!(both.for_peer(true), Ok(Transport::Tcp("127.0.0.1:0".into())));
        assert_eq!(both.for_peer(false), Ok(Transport::Tcp("127.0.0.1:0".into())));
        let per = t("transport = { dem = \"tcp://0.0.0.0:5000\" }");
        assert_eq!(per.for_peer(true), Ok(Transport::Shm));
        assert_eq!(per.for_peer(false), Ok(Transport::Tcp("0.0.0.0:5000".into())));
        for bad in ["tcp://host", "tcp://:5000", "tcp://h:99999", "udp"] {
            let e = t(&format!("transport = \"{bad}\"")).for_peer(true).unwrap_err();
            assert!(e.contains(bad) && e.contains("tcp://HOST:PORT"), "{e}");
        }
    }
}
