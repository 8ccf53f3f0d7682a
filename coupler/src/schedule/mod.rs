// SPDX-License-Identifier: GPL-3.0-or-later
//! The coupling loop (sequential, as CFDEM does it): DEM runs one interval with the forces it
//! was last given, tandem computes void fraction, exchange fields and forces from the new
//! particle state and the current fluid, then the fluid advances one step.
//!
//! Around it, in their own modules: checks before anything starts (`preflight`, `disk`), the
//! non-finite checks of every array crossing the channel (`finite`), particle accounting
//! (`accounting`), the heartbeat (`heartbeat`) and the resume states (`resume`).

mod accounting;
mod channels;
mod coupler_pool;
mod dem_init;
pub mod dem_ranks;
mod dem_resume_script;
mod disk;
mod diverging;
mod error;
mod finite;
mod fluid_peer;
pub mod fluid_ranks;
mod fluid_start;
mod fluid_writes;
mod heartbeat;
mod monitors;
pub mod mpi_hosts;
mod mpi_scratch;
pub use monitors::FORCE_PREFIX;
pub mod preflight;
pub mod resume;
mod timers;

pub use accounting::Accounting;
pub use error::RunError;
pub use timers::StageTimers;

use crate::binaries;
use crate::case::{Case, DdtVoidfraction, Scheme};
use crate::coupling::{ClumpSetup, Coupling, FluidState, Particles};
use crate::output::{self, liveness, ParticleFields, RunReport, Series, Status, Versions, WallTimes};
use crate::peer::{self, Ranks, HangPolicy, Peer, PeerError, PeerSpec};
use crate::rundir::RunDir;
use crate::scene::SceneReport;
use finite::Writer;
use fluid_peer::FluidPeer;
use monitors::MonitorSet;
use resume::SavedState;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tandem_channel::{layout::flags, ArraySpec, PeerKind, Segment};
use timers::{rebook_peer_copy, timed};

/// How often run.json is rewritten during the loop (besides at every resume state).
const REPORT_EVERY: Duration = Duration::from_secs(1);

/// Relative tolerance of the rule interval * dt_DEM == dt_CFD.
const DT_RULE_TOL: f64 = 1e-9;

pub struct RunOptions {
    pub out_dir: PathBuf,
    /// Set by the CLI's signal handler; every wait notices it within ~50 ms.
    pub interrupt: Option<&'static AtomicBool>,
    /// Called with the scene report once the first states are read (`tandem run` prints its
    /// brief); the report also goes into run.json.
    pub on_scene: Option<fn(&SceneReport)>,
    /// Stop after the scene report: the peers start, publish their first state and are stopped
    /// (`tandem scene`).
    pub scene_only: bool,
}

impl RunOptions {
    pub fn new(out_dir: PathBuf, interrupt: Option<&'static AtomicBool>) -> RunOptions {
        RunOptions { out_dir, interrupt, on_scene: None, scene_only: false }
    }
}

/// What the loop tells its caller after each coupling step (for progress display).
#[derive(Debug, Clone, Copy)]
pub struct StepInfo {
    pub step: u64,
    pub steps: u64,
    pub time: f64,
    pub end_time: f64,
    pub elapsed: Duration,
}

pub struct RunOutcome {
    pub report: RunReport,
    pub run_dir: PathBuf,
    /// The scene of the first state (none for a resumed run).
    pub scene: Option<SceneReport>,
}

/// Runs a case to its end time. On failure the run directory keeps everything written so far
/// and run.json says what failed; the error is returned with the run directory named. A case
/// that cannot run as written is refused before the run directory is made.
pub fn run_case(case: &Case, opts: &RunOptions, mut on_step: impl FnMut(&StepInfo)) -> Result<RunOutcome, RunError> {
    preflight::check(case)?;
    dem_ranks::check(case)?;
    fluid_ranks::check(case)?;
    mpi_hosts::check(case)?;
    let fluid_ranked = case.spec.fluid.ranks > 1 && preflight::fluid_needed(case);
    if fluid_ranked {
        fluid_ranks::find_tools()?;
    }
    if case.spec.dem.ranks > 1 || fluid_ranked {
        dem_ranks::find_mpirun()?;
    }
    let dem_dir = case.dem_script.parent().unwrap_or(Path::new("."));
    disk::check_room(&opts.out_dir, disk::tree_size(&case.fluid_dir) + disk::tree_size(dem_dir)).map_err(RunError::Disk)?;
    peer::remove_stale_segments();
    let dir = RunDir::prepare(&opts.out_dir, &case.fluid_dir, &case.dem_script)?;
    let [openfoam, liggghts] = output::package_versions(["openfoam", "liggghts"]);
    let report = RunReport {
        case: case.spec.case.name.clone(),
        case_file: case.file.display().to_string(),
        run_dir: dir.root.display().to_string(),
        spec: serde_json::to_value(&case.spec).unwrap_or(serde_json::Value::Null),
        versions: Versions {
            tandem: env!("CARGO_PKG_VERSION").into(),
            openfoam,
            liggghts,
        },
        status: Status::Running,
        error: None,
        coupling_steps: 0,
        overlapped_steps: 0,
        simulated_time: 0.0,
        dt_cfd: 0.0,
        dt_dem: 0.0,
        spheres: 0,
        cells: 0,
        wall_seconds: WallTimes::default(),
        coupling_stages: Default::default(),
        coupler_threads: 0,
        exchange_per_step: 0.0,
        spheres_outside_mesh: 0,
        particles: Default::default(),
        files: vec![],
        translations: vec![],
        warnings: vec![],
        coupler: liveness::this_process(),
        resume_point: None,
        resumed: vec![],
        scene: None,
    };
    execute(case, opts, dir, report, None, &mut on_step)
}

/// Continues a stopped or killed run from its latest resume state (`tandem run --resume`), in
/// its own run directory `opts.out_dir`.
/// `until`: run on to this time instead of the case's end time (a completed run is extended).
/// Returns the case as the run directory holds it too, for the tutorial's check of the whole run.
pub fn resume_run(opts: &RunOptions, until: Option<f64>, mut on_step: impl FnMut(&StepInfo)) -> Result<(RunOutcome, Case), RunError> {
    let r = resume::prepare(&opts.out_dir, until)?;
    peer::remove_stale_segments();
    let script = r.case.dem_script.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = RunDir::existing(&r.case.dir, &script);
    let mut report = r.report;
    report.status = Status::Running;
    report.error = None;
    report.coupler = liveness::this_process();
    report.resumed.push(output::Resumed { from_time: r.state.time, from_step: r.state.coupling_steps, at: liveness::now_unix() });
    report.translations.extend(r.translations);
    let outcome = execute(&r.case, opts, dir, report, Some(r.state), &mut on_step)?;
    Ok((outcome, r.case))
}

fn execute(
    case: &Case,
    opts: &RunOptions,
    dir: RunDir,
    mut report: RunReport,
    resume: Option<SavedState>,
    on_step: &mut impl FnMut(&StepInfo),
) -> Result<RunOutcome, RunError> {
    let started = Instant::now();
    let before = resume.as_ref().map(|s| s.wall_seconds).unwrap_or_default();
    let _ = report.write(&dir.root);
    let heartbeat = heartbeat::Heartbeat::start(&dir.root);
    let mut timers = StageTimers::default();
    let result = match resume::save_case(&dir.root, &case.spec) {
        Ok(()) => drive(case, opts, &dir, &mut report, &mut timers, started, resume.as_ref(), on_step),
        Err(e) => Err(e),
    };
    drop(heartbeat);
    timers.setup = timers.setup.min(started.elapsed());
    report.wall_seconds = WallTimes {
        cfd: before.cfd + timers.cfd.as_secs_f64(),
        dem: before.dem + timers.dem.as_secs_f64(),
        coupling: before.coupling + timers.coupling.as_secs_f64(),
        exchange: before.exchange + timers.exchange.as_secs_f64(),
        setup: before.setup + timers.setup.as_secs_f64(),
        checkpoints: before.checkpoints + timers.checkpoints.as_secs_f64(),
        total: before.total + started.elapsed().as_secs_f64(),
    };
    report.coupling_stages = timers.coupling_stages.pairs().iter().map(|(k, v)| (k.to_string(), *v)).collect();
    report.exchange_per_step = if report.coupling_steps > 0 { report.wall_seconds.exchange / report.coupling_steps as f64 } else { 0.0 };
    report.files = list_outputs(&dir.root);
    match result {
        Ok(scene) => {
            report.status = Status::Completed;
            report.write(&dir.root).map_err(RunError::Output)?;
            Ok(RunOutcome { report, run_dir: dir.root, scene })
        }
        Err(e) => {
            let interrupted = matches!(e, RunError::Peer(PeerError::Interrupted));
            let e = match disk::full_disk_note(&dir.root, &e.to_string()) {
                Some(note) if !interrupted => RunError::DiskFull { note, cause: Box::new(e) },
                _ => e,
            };
            report.status = if interrupted { Status::Interrupted } else { Status::Failed };
            report.error = Some(e.to_string());
            let _ = report.write(&dir.root);
            Err(RunError::InRunDir { run_dir: dir.root.clone(), cause: Box::new(e) })
        }
    }
}

pub(crate) use crate::output::time_text;

/// Warnings of the particle accounting go to stderr and run.json; with `on_particle_loss =
/// "fail"` they end the run instead.
fn particle_findings(case: &Case, report: &mut RunReport, f: accounting::Findings) -> Result<(), RunError> {
    Accounting::judge(case.spec.coupling.on_particle_loss, &f).map_err(RunError::ParticleLoss)?;
    for m in f.messages {
        eprintln!("tandem: warning: {m}");
        report.warnings.push(m);
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn drive(
    case: &Case,
    opts: &RunOptions,
    dir: &RunDir,
    report: &mut RunReport,
    timers: &mut StageTimers,
    started: Instant,
    resume: Option<&SavedState>,
    on_step: &mut impl FnMut(&StepInfo),
) -> Result<Option<SceneReport>, RunError> {
    let interrupt = opts.interrupt;
    let spec = &case.spec;
    let startup = Duration::from_secs_f64(spec.coupling.startup_timeout_s);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let scheme = spec.coupling.scheme.resolve(spec.dem.ranks + spec.fluid.ranks, cores);
    // Busy at once: one code's ranks in the sequential scheme (the codes and the coupler take
    // turns), both codes' when they overlap.
    let busy = match scheme {
        Scheme::Sequential => spec.dem.ranks.max(spec.fluid.ranks),
        _ => spec.dem.ranks + spec.fluid.ranks,
    };
    let hang = HangPolicy::with_floor(spec.coupling.timeout_s, startup, crate::peer::hang_floor_for(busy, cores));

    if resume.is_none() {
        report.translations = crate::rundir::align_control_dict(&dir.fluid, spec.fluid.dt, spec.coupling.end_time)?;
        // On several ranks the coupled script keeps the user's grid (checked before the run);
        // everything else the bridge runs (an init script) runs serially.
        let keep = (spec.dem.ranks > 1).then_some(dir.dem_script.as_path());
        report.translations.extend(crate::rundir::serial_processors(&dir.dem, keep));
        if let Some(f) = spec.fluid.mesh_refinement {
            report.translations.extend(crate::rundir::refine_block_mesh(&dir.fluid, f).map_err(RunError::Model)?);
        }
        if let Some(f) = spec.clumps.as_ref().and_then(|c| c.resolution) {
            let mut scripts = vec![dir.dem_script.clone()];
            scripts.extend(spec.dem.init_script.as_ref().map(|i| dir.dem.join(i.file_name().unwrap_or_default())));
            report.translations.extend(crate::rundir::rebuild_clump_templates(&dir.dem, &scripts, f).map_err(RunError::Model)?);
        }
        if spec.coupling.scheme == Scheme::Auto {
            report.translations.push(format!("coupling.scheme = \"auto\" -> \"{}\" ({} + {} ranks on {cores} cores)", scheme.name(), spec.dem.ranks, spec.fluid.ranks));
        }
    }
    let _ = report.write(&dir.root);
    let mesh = fluid_start::prepare_mesh(&dir.fluid)?;
    report.cells = mesh.n_cells() as u64;
    let gravity = crate::coupling::read_gravity(&dir.fluid).map_err(|e| RunError::Model(e.to_string()))?;
    let mut coupling = match crate::models::clump_kinds(case).map_err(|e| RunError::Model(e.to_string()))? {
        Some(kinds) => {
            let shading_resolution = spec.clumps.as_ref().map_or(crate::clumps::table::DEFAULT_RESOLUTION, |c| c.shading_resolution);
            Coupling::with_clumps(spec, mesh, gravity, ClumpSetup { kinds, shading_resolution, base_dir: case.dir.clone() })
        }
        None => Coupling::new(spec, mesh, gravity),
    }
    .map_err(|e| RunError::Model(e.to_string()))?;

    let solver = binaries::find(binaries::SOLVER, "TANDEM_SOLVER", "build it with scripts/build-solver.sh")?;
    let bridge = binaries::find(binaries::BRIDGE, "TANDEM_LIGGGHTS_BRIDGE", "build it with cargo build --release")?;

    let n_cells = coupling.n_cells();
    let fluid_arrays: Vec<ArraySpec> = coupling.fluid_arrays().into_iter().map(ArraySpec).collect();
    let dem_arrays: Vec<ArraySpec> = coupling.dem_arrays().into_iter().map(ArraySpec).collect();
    // An effect not asked for costs nothing: without a force that needs the fluid, OpenFOAM is
    // not started at all and the coupling step is interval * dt_DEM.
    let needs_fluid = coupling.needs_fluid();
    let (fluid_channel, dem_channel) = (channels::Channel::of(case, PeerKind::Fluid)?, channels::Channel::of(case, PeerKind::Dem)?);
    let fluid_n = if needs_fluid { spec.fluid.ranks } else { 1 };
    let (pool, threads_note) = coupler_pool::CouplerPool::new(spec.coupling.threads, &[spec.dem.ranks, fluid_n], cores);
    if resume.is_none() {
        report.translations.push(threads_note);
    }
    report.coupler_threads = pool.threads() as u64;
    if spec.fluid.ranks > 1 && !needs_fluid {
        report.translations.push(format!("fluid.ranks = {}: OpenFOAM does not run (no listed force needs the fluid)", spec.fluid.ranks));
    }
    // Decomposed: the subdomains' local cells, mapped to the serial mesh at the channel.
    let cells = if fluid_n > 1 {
        let (decompose_par, _) = fluid_ranks::find_tools()?;
        // A resumed run too: its start time was reconstructed (resume::prepare) and is decomposed anew.
        report.translations.extend(fluid_ranks::decompose(&dir.fluid, fluid_n, coupling.mesh(), &decompose_par)?);
        Some(crate::mesh::CellDecomposition::read(&dir.fluid, fluid_n, n_cells).map_err(|e| RunError::Model(format!("the decomposed fluid case: {e}")))?)
    } else {
        None
    };
    let fluid_base = peer::unique_segment_name("fluid");
    let mut fluid_segs: Vec<Segment> = if needs_fluid {
        let rows = cells.as_ref().map(|c| c.local_counts()).unwrap_or_else(|| vec![n_cells]);
        rows.iter()
            .enumerate()
            .map(|(r, &n)| {
                let name = if fluid_n == 1 { fluid_base.clone() } else { tandem_channel::rank_name(&fluid_base, r) };
                fluid_channel.segment(&name, PeerKind::Fluid, n, &fluid_arrays)
            })
            .collect::<Result<_, _>>()?
    } else {
        vec![]
    };
    let ranks = spec.dem.ranks;
    // dem.max_spheres counts the script's spheres; clumps.resolution multiplies them
    let capacity = match spec.clumps.as_ref().and_then(|c| c.resolution) {
        Some(f) if f > 1.0 => {
            let c = (spec.dem.max_spheres as f64 * f).ceil() as usize;
            report.translations.push(format!("dem.max_spheres {} -> {c} rows per DEM channel (clumps.resolution = {f})", spec.dem.max_spheres));
            c
        }
        _ => spec.dem.max_spheres,
    };
    let dem_base = peer::unique_segment_name("dem");
    // One channel per rank (see peer::ranks); a serial run keeps the one it always had.
    let dem_segs: Vec<Segment> = (0..ranks)
        .map(|r| {
            let name = if ranks == 1 { dem_base.clone() } else { tandem_channel::rank_name(&dem_base, r) };
            dem_channel.segment(&name, PeerKind::Dem, capacity, &dem_arrays)
        })
        .collect::<Result<_, _>>()?;

    let fluid_spec = PeerSpec {
        label: "OpenFOAM (tandemPisoFoam)".into(),
        program: solver,
        args: vec!["-case".into(), dir.fluid.clone().into_os_string()],
        cwd: dir.fluid.clone(),
        // No floating-point trap: tandem checks what the fluid publishes every step and names
        // the array, cell and time (finite.rs) instead of a SIGFPE backtrace.
        env: vec![("WM_PROJECT_DIR".into(), "/usr/share/openfoam".into()), ("FOAM_SIGFPE".into(), "false".into())],
        log: dir.root.join("log.tandemPisoFoam"),
    };
    let dem_spec = PeerSpec {
        label: "LIGGGHTS (liggghts-bridge)".into(),
        program: bridge,
        args: vec![
            "--in".into(),
            dir.dem_script.clone().into_os_string(),
            "--log".into(),
            dir.root.join("log.liggghts").into_os_string(),
            "--run-style".into(),
            match spec.dem.run_style {
                crate::case::RunStyle::Full => "full".into(),
                crate::case::RunStyle::Fast => "fast".into(),
            },
        ],
        cwd: dir.dem.clone(),
        // A serial bridge is an MPI singleton: Open MPI would start an orted for it (with its
        // display probing), ~0.1 s of every run's start; isolated, it needs none. Ignored by
        // ranks that mpirun starts.
        env: vec![("OMPI_MCA_ess_singleton_isolated".into(), "1".into())],
        // LIGGGHTS screen output (errors included) and the bridge's own lines.
        log: dir.root.join("log.liggghts-screen"),
    };

    if let (Some(init), None) = (&spec.dem.init_script, resume) {
        dem_init::run_init_script(&dem_spec, &dir.dem.join(init.file_name().unwrap_or_default()), &dir.root)?;
    }
    // Written before the start: the solver reads them while it sets up (over TCP it gets the
    // header once, when it connects).
    for seg in fluid_segs.iter_mut() {
        let h = seg.header_mut();
        h.rho = spec.fluid.rho;
        h.substeps = 1;
        h.flags = match spec.coupling.model_type {
            crate::case::ModelType::A => flags::MODEL_A,
            _ => 0,
        } | match spec.coupling.ddt_voidfraction {
            DdtVoidfraction::Off => 0,
            DdtVoidfraction::TimeDerivative => flags::DDT_VOIDFRACTION,
            DdtVoidfraction::ParticleFlux => flags::DDT_VOIDFRACTION_PARTICLE_FLUX,
        } | if spec.coupling.solve_flow { 0 } else { flags::NO_FLOW_SOLVE }
            | if resume.is_some() { flags::RESUMED } else { 0 };
    }
    // Declared before the peers so that they go after them, when the ranks are gone.
    let (mut fluid_scratch, mut dem_scratch) = (None, None);
    let mut fluid = match (fluid_segs.len(), cells) {
        (0, _) => None,
        (1, None) => {
            let seg = fluid_segs.into_iter().next().ok_or_else(|| RunError::Channel("no fluid segment".into()))?;
            Some(FluidPeer::new(Ranks::new(fluid_spec.label.clone(), vec![fluid_channel.spawn(case, &fluid_spec, seg, hang.clone(), startup, interrupt)?]), None, n_cells))
        }
        (_, cells) => {
            let mut args: Vec<std::ffi::OsString> = vec!["-parallel".into()];
            args.extend(fluid_spec.args.iter().cloned());
            let ranked = under_mpirun(case, mpi_hosts::Code::Fluid, &fluid_spec, &fluid_channel, fluid_n, &args, &mut fluid_scratch)?;
            let peers = Peer::spawn_ranks(&ranked, fluid_segs, fluid_channel.rendezvous(case, &fluid_base)?, hang.clone(), startup, interrupt)?;
            Some(FluidPeer::new(Ranks::new(format!("{} on {fluid_n} MPI ranks", fluid_spec.label), peers), cells, n_cells))
        }
    };
    let mut dem = if ranks == 1 {
        let seg = dem_segs.into_iter().next().ok_or_else(|| RunError::Channel("no DEM segment".into()))?;
        Ranks::new(dem_spec.label.clone(), vec![dem_channel.spawn(case, &dem_spec, seg, hang, startup, interrupt)?])
    } else {
        let ranked = under_mpirun(case, mpi_hosts::Code::Dem, &dem_spec, &dem_channel, ranks, &dem_spec.args, &mut dem_scratch)?;
        Ranks::new(format!("{} on {ranks} MPI ranks", dem_spec.label), Peer::spawn_ranks(&ranked, dem_segs, dem_channel.rendezvous(case, &dem_base)?, hang, startup, interrupt)?)
    };
    dem.set_substeps(spec.coupling.interval);

    // Both initialise at once; wait for each HELLO, then drop the names: from here on no crash
    // of anyone can leave a segment behind.
    let fluid_cells = match fluid.as_mut() {
        Some(fluid) => {
            let cells = fluid.hello(startup, interrupt)?;
            fluid.unlink();
            Some(cells)
        }
        None => None,
    };
    dem.hello(startup, interrupt)?;
    dem.unlink();

    if let Some(cells) = fluid_cells.filter(|c| *c != n_cells) {
        return Err(RunError::Model(format!(
            "the fluid solver has {cells} cells but tandem read {n_cells} from {}/constant/polyMesh",
            dir.fluid.display()
        )));
    }
    let dt_dem = dem.first().header().dt;
    let dt_cfd = fluid.as_ref().map(|f| f.first().header().dt).unwrap_or(spec.coupling.interval as f64 * dt_dem);
    if fluid.is_none() {
        report.translations.push("no listed force needs the fluid: OpenFOAM was not started (coupling step = interval * dt_DEM)".into());
    }
    report.dt_cfd = dt_cfd;
    report.dt_dem = dt_dem;
    // Rate-based forces (virtual mass) differentiate over one coupling interval = the CFD step.
    coupling.set_coupling_dt(dt_cfd);
    let interval = spec.coupling.interval;
    if ((interval as f64 * dt_dem) - dt_cfd).abs() > DT_RULE_TOL * dt_cfd {
        return Err(RunError::TimeStep { interval, dt_dem, dt_cfd, file: case.file.clone() });
    }
    let t0 = match (fluid.as_ref(), resume) {
        (Some(f), _) => f.first().header().time,
        (None, Some(s)) => s.time,
        (None, None) => 0.0,
    };
    // Checked before the run with the case's deltaT; here with what the codes said.
    let remaining = preflight::whole_steps(t0, spec.coupling.end_time, dt_cfd).map_err(|what| {
        RunError::Case(crate::case::CaseError::Invalid { file: case.file.clone(), key: "coupling.end_time".into(), what })
    })?;
    let k0 = resume.map(|s| s.coupling_steps).unwrap_or(0);
    let steps = k0 + remaining;

    let mut series_cols = vec!["time [s]".to_string()];
    let monitor_set = MonitorSet::new(&spec.output.monitors);
    series_cols.extend(monitor_set.columns(&coupling));
    series_cols.extend(Accounting::COLUMNS.iter().map(|c| c.to_string()));
    let series_path = dir.root.join("series.csv");
    let mut series = match resume {
        Some(s) => Series::resume(&series_path, &series_cols, s.series_rows),
        None => Series::create(&series_path, &series_cols),
    }
    .map_err(RunError::Output)?;
    let mut series_rows = resume.map(|s| s.series_rows).unwrap_or(0);
    let vtk_dir = dir.root.join("particles");
    std::fs::create_dir_all(&vtk_dir).map_err(|e| RunError::Output(output::OutputError { path: vtk_dir.clone(), source: e }))?;

    let mut particles = Particles::default();
    let mut fluid_state = FluidState::default();
    let (mut fluid_copy, mut dem_copy) = (0.0, 0.0);
    let mut accounting = resume.map(|s| s.accounting.clone()).unwrap_or_default();
    let mut checkpoints = resume::Checkpoints::new(&dir.root, resume);
    let prior = resume.map(|s| s.wall_seconds).unwrap_or_default();
    let dem_label = dem.label.clone();
    let fluid_label = FLUID_LABEL;
    let cell_name = |c: &Coupling, row: usize| match c.cell_centre(row) {
        Some(x) => format!("cell {row} (centre ({:.6e}, {:.6e}, {:.6e}) m)", x[0], x[1], x[2]),
        None => format!("cell {row}"),
    };
    let sphere_name = |p: &Particles, row: usize| match p.id.get(row) {
        Some(id) => format!("sphere id {id} (row {row})"),
        None => format!("sphere row {row}"),
    };

    // Initial state: forces for the first DEM interval come from the initial particles and fluid
    // (a resumed run has them saved: they came from the fluid of the step before its state).
    timed(&mut timers.exchange, || {
        particles.read_ranks(dem.segments());
        if let Some(fluid) = fluid.as_ref() {
            fluid.read(&mut fluid_state);
        }
    });
    check_dem(&dem, Writer::Peer, &dem_label, dem.first().header().time, &|r| sphere_name(&particles, r))?;
    if let Some(f) = fluid.as_ref() {
        f.check(Writer::Peer, fluid_label, t0, &|r| cell_name(&coupling, r))?;
    }
    // The scene decides before the first step (not on resume: the run was judged at its start).
    let scene = match resume {
        None => {
            let fluid_now = fluid.as_ref().map(|_| &fluid_state);
            let sc = crate::scene::gather(case, coupling.mesh(), &particles, fluid_now, dt_cfd, dt_dem);
            let r = crate::scene::assess(&sc);
            report.scene = serde_json::to_value(&r).ok();
            if let Some(f) = opts.on_scene {
                f(&r);
            }
            Some(r)
        }
        Some(_) => None,
    };
    if opts.scene_only {
        stop_peers(&mut dem, fluid.as_mut(), startup, &dir.fluid, fluid_n)?;
        return Ok(scene);
    }
    let speed_bound = scene.as_ref().and_then(|s| s.speed_bound).filter(|b| *b > 0.0 && !particles.is_empty());
    match resume {
        Some(s) => coupling.restore_state(&s.coupling, &particles.id).map_err(|e| RunError::Resume(e.to_string()))?,
        None => {
            timed(&mut timers.coupling, || pool.run(|| coupling.compute(&particles, &fluid_state))).map_err(|e| RunError::Model(e.to_string()))?;
            let f = accounting.observe(t0, &particles.id, &particles.x, coupling.sphere_cells()).map_err(RunError::Model)?;
            particle_findings(case, report, f)?;
        }
    }
    timed(&mut timers.exchange, || {
        write_dem(&coupling, &mut dem);
        if let Some(fluid) = fluid.as_mut() {
            fluid.write(&coupling);
        }
    });
    check_dem(&dem, Writer::Tandem, &dem_label, t0, &|r| sphere_name(&particles, r))?;
    timers.setup = started.elapsed();
    report.spheres = particles.len() as u64;
    if resume.is_none() {
        write_vtk(&vtk_dir, 0, t0, &particles, coupling.particle_forces())?;
    }

    let loop_start = Instant::now();
    let mut last_report = loop_start;
    let mut time = t0;
    let concurrent = scheme == Scheme::Concurrent && fluid.is_some();
    // A decomposed fluid writes its time directories in processor<r>/ (rebuilt at the end, or
    // by a resume).
    let fluid_times = match fluid.as_ref().is_some_and(|f| f.is_decomposed()) {
        true => dir.fluid.join("processor0"),
        false => dir.fluid.clone(),
    };
    if !matches!(spec.coupling.scheme, Scheme::Sequential | Scheme::Auto) && fluid.is_none() {
        report.translations.push(format!("coupling.scheme = \"{}\": OpenFOAM does not run, so there is nothing to overlap (sequential)", spec.coupling.scheme.name()));
    }
    let overlapped = scheme == Scheme::Overlapped && fluid.is_some();
    let fluid_writes = fluid_writes::FluidWrites::read(&dir.fluid, t0);
    // Overlapped: the DEM's interval k+1 was started beside CFD step k.
    let mut dem_ahead = false;
    for k in k0..steps {
        let mut wrote = false;
        if dem_ahead {
            timed(&mut timers.dem, || dem.finish_step(interrupt))?;
            dem_ahead = false;
        } else if concurrent {
            // DEM interval k+1 beside CFD step k: both got their inputs from the last compute,
            // so the fluid sees the particles of one interval before (its measured cost: README).
            timed(&mut timers.dem, || dem.start_step(k))?;
            let fluid = fluid.as_mut().ok_or_else(|| RunError::Model("concurrent scheme without a fluid".into()))?;
            (time, wrote) = step_fluid(fluid, k, interrupt, timers, &mut fluid_copy, &mut fluid_state, time, &|r| cell_name(&coupling, r))?;
            // What the DEM takes beyond the CFD step (the part that did not overlap).
            timed(&mut timers.dem, || dem.finish_step(interrupt))?;
        } else {
            timed(&mut timers.dem, || dem.step(k, interrupt))?;
        }
        rebook_peer_copy(&mut timers.dem, &mut timers.exchange, &mut dem_copy, dem.peer_copy_seconds());
        timed(&mut timers.exchange, || particles.read_ranks(dem.segments()));
        let dem_time = dem.first().header().time;
        check_dem(&dem, Writer::Peer, &dem_label, dem_time, &|r| sphere_name(&particles, r))?;
        if let Some(bound) = speed_bound {
            diverging::check(&particles, bound, dem_time, &|r| sphere_name(&particles, r))?;
        }
        let stats = timed(&mut timers.coupling, || pool.run(|| coupling.compute(&particles, &fluid_state))).map_err(|e| RunError::Model(e.to_string()))?;
        timers.coupling_stages = coupling.stage_times();
        let f = accounting.observe(dem_time, &particles.id, &particles.x, coupling.sphere_cells()).map_err(RunError::Model)?;
        particle_findings(case, report, f)?;
        timed(&mut timers.exchange, || {
            write_dem(&coupling, &mut dem);
            if let Some(fluid) = fluid.as_mut() {
                fluid.write(&coupling);
            }
        });
        check_dem(&dem, Writer::Tandem, &dem_label, dem_time, &|r| sphere_name(&particles, r))?;
        if !concurrent {
            // Overlapped: interval k+1 takes the forces just written and nothing from CFD step
            // k, so it can run beside it; not where a resume state may be taken at this step's
            // write (its LIGGGHTS restart must be at the fluid's time).
            let index = ((dem_time + 0.5 * dt_cfd) / dt_cfd) as u64;
            let state_here = checkpoints.due(k + 1 == steps) && fluid_writes.may_write(index, dem_time - dt_cfd, dt_cfd);
            if overlapped && k + 1 < steps && !state_here {
                run_dem_commands(&spec.dem.commands, k, steps, &mut dem, timers, interrupt)?;
                timed(&mut timers.dem, || dem.start_step(k + 1))?;
                dem_ahead = true;
                report.overlapped_steps += 1;
            }
            match fluid.as_mut() {
                Some(fluid) => (time, wrote) = step_fluid(fluid, k, interrupt, timers, &mut fluid_copy, &mut fluid_state, dem_time, &|r| cell_name(&coupling, r))?,
                None => time = t0 + (k + 1 - k0) as f64 * dt_cfd,
            }
        }
        let mut row = vec![time];
        row.extend(monitor_set.values(&particles, &coupling, &stats));
        row.extend(accounting.row());
        series.row(&row).map_err(RunError::Output)?;
        series_rows += 1;
        let every = spec.output.particle_vtk_every;
        if (every > 0 && (k + 1) % every == 0) || k + 1 == steps {
            write_vtk(&vtk_dir, k + 1, time, &particles, coupling.particle_forces())?;
        }
        if !dem_ahead {
            run_dem_commands(&spec.dem.commands, k, steps, &mut dem, timers, interrupt)?;
        }
        report.coupling_steps = k + 1;
        report.simulated_time = time;
        report.spheres = particles.len() as u64;
        report.spheres_outside_mesh = stats.outside_mesh as u64;
        report.particles = accounting.counts;
        if wrote && !dem_ahead && checkpoints.due(k + 1 == steps) {
            // The fluid wrote a time directory: save the rest of the state at that time (at
            // the end too: `--resume --until` runs a completed run on from there).
            let state = SavedState {
                format: 1,
                coupling_steps: k + 1,
                time,
                fluid_time_dir: String::new(),
                dem_restart: String::new(),
                coupling: coupling.save_state(&particles.id),
                accounting: accounting.clone(),
                series_rows,
                wall_seconds: WallTimes {
                    cfd: prior.cfd + timers.cfd.as_secs_f64(),
                    dem: prior.dem + timers.dem.as_secs_f64(),
                    coupling: prior.coupling + timers.coupling.as_secs_f64(),
                    exchange: prior.exchange + timers.exchange.as_secs_f64(),
                    setup: prior.setup + timers.setup.as_secs_f64(),
                    checkpoints: prior.checkpoints + timers.checkpoints.as_secs_f64(),
                    total: prior.total + started.elapsed().as_secs_f64(),
                },
            };
            let point = timed(&mut timers.checkpoints, || checkpoints.save(&mut dem, interrupt, &fluid_times, state))?;
            report.resume_point = Some(point);
            let _ = report.write(&dir.root);
        }
        if last_report.elapsed() >= REPORT_EVERY {
            // run.json keeps up with the run, so a coupler killed mid-run leaves a readable one.
            let _ = report.write(&dir.root);
            last_report = Instant::now();
        }
        on_step(&StepInfo { step: k + 1, steps, time, end_time: spec.coupling.end_time, elapsed: loop_start.elapsed() });
    }
    report.simulated_time = time;
    for c in &spec.dem.commands {
        if c.at_end || (c.every > 0 && steps % c.every == 0) {
            timed(&mut timers.dem, || dem.execute(&c.command, interrupt))?;
        }
    }
    stop_peers(&mut dem, fluid.as_mut(), startup, &dir.fluid, fluid_n)?;
    if spec.output.fluid_vtk && fluid.is_some() {
        fluid_start::foam_to_vtk(&dir.fluid)?;
    }
    Ok(scene)
}

const FLUID_LABEL: &str = "OpenFOAM (tandemPisoFoam)";

/// The case's DEM commands due after coupling step `k` (not after the last: those run at the
/// end), before the DEM's next interval.
fn run_dem_commands(commands: &[crate::case::DemCommand], k: u64, steps: u64, dem: &mut Ranks, timers: &mut StageTimers, interrupt: Option<&'static AtomicBool>) -> Result<(), RunError> {
    for c in commands {
        if c.every > 0 && (k + 1) % c.every == 0 && k + 1 != steps {
            timed(&mut timers.dem, || dem.execute(&c.command, interrupt))?;
        }
    }
    Ok(())
}

/// `spec` as mpirun starts it on `ranks` ranks with `args`: the code's hostfile and forwarded
/// variables, its ranks' shared-memory files in a directory of the run's own (held in `scratch`,
/// which the caller keeps until the ranks are gone).
#[allow(clippy::too_many_arguments)]
fn under_mpirun(case: &Case, code: mpi_hosts::Code, spec: &PeerSpec, channel: &channels::Channel, ranks: usize, args: &[std::ffi::OsString], scratch: &mut Option<mpi_scratch::MpiScratch>) -> Result<PeerSpec, RunError> {
    let mpirun = dem_ranks::find_mpirun()?;
    let label = match code {
        mpi_hosts::Code::Dem => "dem",
        mpi_hosts::Code::Fluid => "fluid",
    };
    let dir = scratch.insert(mpi_scratch::MpiScratch::create(label).map_err(|e| RunError::Channel(format!("a directory for Open MPI's shared memory: {e}")))?);
    let mut mpirun_args = mpi_hosts::mpirun_options(case, code, &forwarded(spec, channel));
    mpirun_args.extend(dem_ranks::mpirun_args(ranks, dir.path(), &spec.program, args));
    Ok(PeerSpec { args: mpirun_args, program: mpirun, ..spec.clone() })
}

/// The variables mpirun must forward to the ranks (`-x`): the code's own settings, and over TCP
/// the channel's address (ranks on this host would inherit them; ranks on others would not).
fn forwarded<'a>(spec: &'a PeerSpec, channel: &channels::Channel) -> Vec<&'a str> {
    let mut v: Vec<&str> = spec.env.iter().map(|(k, _)| k.as_str()).collect();
    if channel.is_tcp() {
        v.push(tandem_channel::ENV_CHANNEL_TCP);
    }
    v
}

/// Stops both codes at the end of a run (or of a scene's look at the first state); a decomposed
/// fluid's results are reconstructed so that the run directory reads like a serial run's.
fn stop_peers(dem: &mut Ranks, fluid: Option<&mut FluidPeer>, limit: Duration, fluid_dir: &Path, fluid_n: usize) -> Result<(), RunError> {
    dem.stop(limit)?;
    if let Some(fluid) = fluid {
        fluid.stop(limit)?;
        if fluid.is_decomposed() {
            let (_, reconstruct_par) = fluid_ranks::find_tools()?;
            fluid_ranks::reconstruct(fluid_dir, fluid_n, &reconstruct_par)?;
        }
    }
    Ok(())
}

/// One CFD step: tandem's inputs checked (written at `input_time`), the step, the fluid read back
/// and checked; the fluid's time after it and whether it wrote a time directory.
#[allow(clippy::too_many_arguments)]
fn step_fluid(
    fluid: &mut FluidPeer,
    k: u64,
    interrupt: Option<&'static AtomicBool>,
    timers: &mut StageTimers,
    copy_seconds: &mut f64,
    state: &mut FluidState,
    input_time: f64,
    cell_name: &dyn Fn(usize) -> String,
) -> Result<(f64, bool), RunError> {
    let label = FLUID_LABEL;
    fluid.check(Writer::Tandem, label, input_time, cell_name)?;
    timed(&mut timers.cfd, || fluid.step(k, interrupt))?;
    rebook_peer_copy(&mut timers.cfd, &mut timers.exchange, copy_seconds, fluid.peer_copy_seconds());
    timed(&mut timers.exchange, || fluid.read(state));
    let time = fluid.first().header().time;
    fluid.check(Writer::Peer, label, time, cell_name)?;
    Ok((time, fluid.wrote_time()))
}

/// Forces (and what else the DEM takes) into each rank's channel, its own rows only.
fn write_dem(coupling: &Coupling, dem: &mut Ranks) {
    for (seg, rows) in dem.segments_mut() {
        coupling.write_dem_rows(seg, rows);
    }
}

/// The non-finite check of every rank's rows; `name` takes the gathered row.
fn check_dem(dem: &Ranks, writer: Writer, label: &str, time: f64, name: &dyn Fn(usize) -> String) -> Result<(), RunError> {
    for (seg, rows) in dem.segments() {
        finite::check(seg, writer, rows.len(), label, time, &|r| name(rows.start + r))?;
    }
    Ok(())
}

fn write_vtk(dir: &Path, step: u64, time: f64, p: &Particles, force: &[[f64; 3]]) -> Result<(), RunError> {
    let path = dir.join(format!("particles_{step:06}.vtk"));
    output::write_particles_vtk(&path, time, &ParticleFields { id: &p.id, radius: &p.radius, x: &p.x, v: &p.v, force })
        .map_err(RunError::Output)
}

fn list_outputs(root: &Path) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(root)
        .map(|d| d.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    files.sort();
    files
}
