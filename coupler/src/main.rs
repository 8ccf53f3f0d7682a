// SPDX-License-Identifier: GPL-3.0-or-later
//! The `tandem` command line: the only place that decides how errors are printed.

use anyhow::Context;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use tandem::case::Case;
use tandem::schedule::{self, RunOptions, StepInfo};

#[derive(Parser)]
#[command(name = "tandem", version, about = "CFD-DEM coupling of real OpenFOAM and real LIGGGHTS")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case file or a CFDEM case directory (without one: the embedded settling case).
    Run {
        /// The case file (TOML), a directory holding case.toml, or a CFDEM case directory (CFD/
        /// with couplingProperties, DEM/).
        case: Option<PathBuf>,
        /// Continue the stopped or killed run in this run directory from its latest resume state.
        #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["case", "out"])]
        resume: Option<PathBuf>,
        /// With --resume: run on to this simulated time, s, instead of the case's end time (a
        /// completed run is extended from its last state).
        #[arg(long, value_name = "T", requires = "resume")]
        until: Option<f64>,
        /// Run directory (default: runs/<case name>-<date>-<time> in the current directory).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one line per 10 % instead of a progress bar.
        #[arg(long)]
        plain: bool,
    },
    /// Write the tandem case file equivalent to a CFDEM case directory (CFD/, DEM/).
    ImportCfdem {
        dir: PathBuf,
        /// Where to write it (default: standard output).
        #[arg(long)]
        out: Option<PathBuf>,
        /// MPI ranks for each code: serial (default), case (CFDEM's decomposeParDict and
        /// processors grid), or a number.
        #[arg(long, default_value = "serial")]
        ranks: tandem::cfdem::ImportRanks,
    },
    /// Check a case file without running anything.
    Check { case: PathBuf },
    /// The scene's dimensionless numbers and what follows from each: effects it needs that the
    /// case leaves out, listed ones that are negligible, settings that go unstable. Starts the
    /// peers for their first state and stops them.
    Scene {
        /// The case file, or a directory holding case.toml.
        case: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// Then run short coupled probes (the first tenth of the end time) with every listed
        /// force (measuring each against drag and weight) and without each non-drag one, write a
        /// pruned case without those small by both measures (under --out), and run the case's
        /// check on the case and on the pruned case.
        #[arg(long)]
        probe: bool,
        /// Where the probes go (default: runs/probe-<case>-<date>-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a case once per value of KEY (keys given together vary together) and show accuracy
    /// against wall time: study.csv, study.svg and a verdict.
    Study {
        case: PathBuf,
        /// KEY=v1,v2,... e.g. coupling.interval=10,50,100 or void_fraction.model=centre,divided
        #[arg(long, required_unless_present = "cross")]
        vary: Vec<tandem::study::Vary>,
        /// KEY=v1,v2,...: a knob of a grid; every combination of the --cross knobs (and of the
        /// --vary group) is run, and the Pareto front of error against wall time is marked.
        #[arg(long)]
        cross: Vec<tandem::study::Vary>,
        /// Study directory (default: runs/study-<case>-<date>-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a clump template (body frame) and the matching LIGGGHTS particletemplate/multisphere
    /// command; report the union's volume, d_v, surface, sphericity, principal inertia and the
    /// shading for flow along its body axes.
    Clump(ClumpArgs),
    /// Run a tutorial's reference check again on a finished run directory.
    Verify { case: PathBuf, run_dir: PathBuf },
    /// Spout-fluid bed runs side by side: every run's time-averaged vertical particle velocity
    /// across the width on one figure (profiles.svg, profiles.csv) and the runtime table
    /// (runtime.csv: simulated seconds per wall hour, cfd / dem / coupling / exchange).
    SpoutBed {
        run_dirs: Vec<PathBuf>,
        /// A case file whose [check] kind = "spout_bed" gives the profile's parameters to runs
        /// whose own case has none.
        #[arg(long)]
        case: Option<PathBuf>,
        /// Output directory (default: runs/spout-bed-<date>-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Average the snapshots up to this time (s) only: runs of different lengths compared
        /// over the same window (default: each run up to its last snapshot).
        #[arg(long)]
        until: Option<f64>,
        /// Weigh the time average by sphere samples ("particles", as particle tracking) or by
        /// snapshots ("frames", as PIV) instead of as each run's check says.
        #[arg(long, value_parser = parse_weighting)]
        weighting: Option<tandem::case::ProfileWeighting>,
        /// Sample only the spheres within this depth (m) of the front plate, as a camera sees
        /// them, instead of as each run's check says.
        #[arg(long)]
        front_layer: Option<f64>,
    },
    /// Compare two runs: tandem run directories or native CFDEM output folders. Prints a table,
    /// writes compare.csv and plots/*.svg; exit status 2 when a --tol is exceeded.
    Compare {
        /// Reference side: differences are B - A, relative to max |A|.
        a: PathBuf,
        b: PathBuf,
        /// Only these quantities (repeatable or comma-separated; a trailing * matches a prefix).
        #[arg(long = "quantity", value_delimiter = ',')]
        quantity: Vec<String>,
        /// NAME=REL: relative max difference of NAME <= REL (NAME:rms=REL, NAME:end=REL for the
        /// relative RMS / end difference). Repeatable.
        #[arg(long)]
        tol: Vec<tandem::compare::Tolerance>,
        /// Fluid density [kg/m^3] of native sides (for dp_probes; tandem runs record theirs).
        #[arg(long)]
        rho: Option<f64>,
        /// DEM time step [s] of native sides, for dump times (default: their in.* scripts).
        #[arg(long)]
        dt_dem: Option<f64>,
        /// Vertical axis for the lower/upper-half particle statistics (default: from constant/g).
        #[arg(long, value_parser = tandem::compare::parse_axis)]
        up: Option<usize>,
        /// Compare fields at every common OpenFOAM time directory, not only the last.
        #[arg(long)]
        all_times: bool,
        /// Output directory (default: runs/compare-<date>-<time>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Drag of fixed particles by CFD (blockMesh + snappyHexMesh + simpleFoam, or pimpleFoam time-averaged; forces function
    /// objects): one dataset row per shape, orientation and Re; resumes a partly done dataset.
    DragCfd(DragCfdArgs),
    /// Fit the W coefficients of MultiSphereDrag to a drag-cfd dataset (particle swarm,
    /// seeded): coefficient files for the full W (22 of 24 free, a lone sphere W = 1), the seed's 24 and a reduced (8) W, and a report with
    /// errors per shape and orientation, held-out shape and Re range, chain shape factors.
    Calibrate(CalibrateArgs),
}

#[derive(clap::Args)]
struct CalibrateArgs {
    /// The dataset CSV written by `tandem drag-cfd`.
    #[arg(long)]
    dataset: PathBuf,
    /// Output directory (coefficient files, calibration.md, .csv, .svg).
    #[arg(long)]
    out: PathBuf,
    /// Sphere curve W multiplies: Clift (the standard curve; default), Morrison, DallaValle.
    #[arg(long, default_value = "Clift")]
    sphere_curve: String,
    /// Shape fitted without and tested on (generalisation).
    #[arg(long)]
    hold_out_shape: Option<String>,
    /// Reynolds numbers >= this fitted without and tested on.
    #[arg(long)]
    hold_out_re: Option<f64>,
    #[arg(long, default_value_t = tandem::calibrate::fit::FitOptions::default().seed)]
    seed: u64,
    #[arg(long, default_value_t = tandem::calibrate::fit::FitOptions::default().particles)]
    particles: usize,
    #[arg(long, default_value_t = tandem::calibrate::fit::FitOptions::default().iterations)]
    iterations: u64,
    /// Nelder-Mead iterations per polish round after each swarm (0: none).
    #[arg(long, default_value_t = tandem::calibrate::fit::FitOptions::default().polish_iterations)]
    polish: u64,
    /// Independent swarms per fit (seeds seed, seed + 1, ...); the best is kept.
    #[arg(long, default_value_t = tandem::calibrate::fit::FitOptions::default().starts)]
    starts: u32,
    /// Weight of each sphere's drag error in the cost beside the clump's (0: clump Cd only).
    #[arg(long, default_value_t = tandem::calibrate::fit::FitOptions::default().sphere_weight)]
    sphere_weight: f64,
    /// Divide out the mesh's own error, measured on the dataset's lone sphere at each Re, from
    /// every sphere's drag before fitting (the cases share the cells per diameter).
    #[arg(long)]
    mesh_bias: bool,
    /// Fit only the rows with Re >= this (on d_v).
    #[arg(long, default_value_t = 0.0)]
    re_min: f64,
    /// Fit only the rows with Re <= this (on d_v).
    #[arg(long, default_value_t = f64::INFINITY)]
    re_max: f64,
}

#[derive(clap::Args)]
struct DragCfdArgs {
    /// Shapes: sphere, chainN, cylinderN, square, hexagon, torusN (touching spheres; @S for the
    /// spacing, e.g. cylinder4@0.6) or file:PATH. Repeatable or comma-separated.
    #[arg(long = "shape", value_delimiter = ',', required = true)]
    shapes: Vec<String>,
    /// Flow directions in the template frame: axis letters (z, x, xz, -y) or a,b,c. A lone
    /// sphere uses the first only.
    #[arg(long = "orientation", value_delimiter = ' ', default_value = "z x xz")]
    orientations: Vec<tandem::dragcfd::Orientation>,
    /// Reynolds numbers on the volume-equivalent diameter (comma-separated).
    #[arg(long = "re", value_delimiter = ',', required = true)]
    reynolds: Vec<f64>,
    /// The dataset CSV (appended; finished cases are skipped).
    #[arg(long)]
    dataset: PathBuf,
    /// Case directories (default: <dataset stem>-cases beside the dataset).
    #[arg(long)]
    work: Option<PathBuf>,
    /// Cases run at once (each serially).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Surface cells per sphere diameter (a power of two).
    #[arg(long, default_value_t = tandem::dragcfd::CaseSettings::default().cells_per_diameter)]
    cells_per_d: u32,
    /// Prism layers on the spheres.
    #[arg(long, default_value_t = tandem::dragcfd::CaseSettings::default().layers)]
    layers: u32,
    /// Domain width over the body's extent at Re >= 0.3.
    #[arg(long, default_value_t = tandem::dragcfd::CaseSettings::default().domain_widths)]
    domain: f64,
    /// Domain width over the body's extent below Re 0.3.
    #[arg(long, default_value_t = tandem::dragcfd::CaseSettings::default().domain_widths_low_re)]
    domain_low_re: f64,
    /// Stop when the window-averaged Cd and the current one differ by less than this fraction
    /// of the standard-curve Cd at the case's Re.
    #[arg(long, default_value_t = tandem::dragcfd::CaseSettings::default().cd_tolerance)]
    cd_tolerance: f64,
    /// Iteration limit per case (steady).
    #[arg(long, default_value_t = tandem::dragcfd::CaseSettings::default().max_iterations)]
    max_iterations: u32,
    /// steady (simpleFoam, until Cd settles) or transient (pimpleFoam from an impulsive start,
    /// forces time-averaged: for the unsteady wakes above Re ~270). Part of a case's key: a
    /// transient case does not replace a steady one in the dataset.
    #[arg(long, default_value = "steady")]
    solver: tandem::dragcfd::FlowSolver,
    /// Transient: simulated time in body extents / U.
    #[arg(long, default_value_t = tandem::dragcfd::TransientSettings::default().span)]
    span: f64,
    /// Transient: the forces are averaged from this fraction of the span on.
    #[arg(long, default_value_t = tandem::dragcfd::TransientSettings::default().average_from)]
    average_from: f64,
    /// Transient: largest Courant number.
    #[arg(long, default_value_t = tandem::dragcfd::TransientSettings::default().max_courant)]
    max_courant: f64,
    /// Keep meshes and fields of finished cases.
    #[arg(long)]
    keep_fields: bool,
}

#[derive(clap::Args)]
struct ClumpArgs {
    #[command(subcommand)]
    shape: ClumpShape,
    /// Template file to write (default: <shape>.multisphere, or <file stem>-body.multisphere).
    #[arg(long, global = true)]
    out: Option<PathBuf>,
    /// Particle density [kg/m^3]: prints the LIGGGHTS command with the exact mass and inertia.
    #[arg(long, global = true)]
    density: Option<f64>,
    /// How LIGGGHTS gets mass and inertia: tandem's exact values with use_density (exact volume)
    /// or use_volume (LIGGGHTS' Monte-Carlo volume), or LIGGGHTS' own Monte Carlo.
    #[arg(long, global = true, value_enum, default_value = "use-density")]
    mass: MassArg,
    /// LIGGGHTS fix id of the template.
    #[arg(long, global = true, default_value = "pts1")]
    fix_id: String,
    /// LIGGGHTS random seed (a prime > 10000).
    #[arg(long, global = true, default_value_t = 15_485_863)]
    seed: u64,
    #[arg(long, global = true, default_value_t = 1)]
    atom_type: u32,
    /// LIGGGHTS multisphere type (1, 2, ... per template).
    #[arg(long = "type", global = true, default_value_t = 1)]
    multisphere_type: u32,
    /// LIGGGHTS Monte-Carlo tries (>= 1000; used for the per-sphere volume weights even with
    /// exact mass and inertia).
    #[arg(long, global = true, default_value_t = 1_000_000)]
    ntry: u64,
    /// The coefficient of restitution wanted for the clump: prints, per landing face, what
    /// LIGGGHTS gives it and the coefficient to give LIGGGHTS instead.
    #[arg(long, global = true)]
    restitution: Option<f64>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MassArg {
    UseDensity,
    UseVolume,
    MonteCarlo,
}

#[derive(clap::Args)]
struct SizeArgs {
    /// Sphere radius [m] (the seed's: 1.5 mm).
    #[arg(long, default_value_t = tandem::clumps::shapes::SEED_RADIUS)]
    radius: f64,
    /// Neighbour centre distance over the sphere diameter (1 = touching, < 1 overlapping).
    #[arg(long, default_value_t = 1.0)]
    spacing: f64,
}

#[derive(Subcommand)]
enum ClumpShape {
    /// n spheres on a line (the z axis).
    Chain {
        #[arg(long, default_value_t = 2)]
        n: usize,
        #[command(flatten)]
        size: SizeArgs,
    },
    /// n spheres along an axis (the seed's cylinder: 4).
    Cylinder {
        #[arg(long, default_value_t = 4)]
        n: usize,
        #[command(flatten)]
        size: SizeArgs,
    },
    /// 2 x 2 spheres in a plane.
    Square {
        #[command(flatten)]
        size: SizeArgs,
    },
    /// A ring of 6 spheres.
    Hexagon {
        #[command(flatten)]
        size: SizeArgs,
    },
    /// A ring of n spheres (the seed's torus: 12).
    Torus {
        #[arg(long, default_value_t = 12)]
        n: usize,
        #[command(flatten)]
        size: SizeArgs,
    },
    /// An existing template: tandem's format, or with --scale a LIGGGHTS .multisphere file read
    /// as `spheres file PATH scale S` reads it.
    File {
        path: PathBuf,
        #[arg(long)]
        scale: Option<f64>,
    },
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::Relaxed);
}

fn install_signal_handlers() {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
        libc::signal(libc::SIGHUP, on_signal as *const () as libc::sighandler_t);
    }
}

fn main() {
    let cli = Cli::parse();
    let code = match on_one_coupler_thread_unless_asked(|| run(cli)) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("tandem: error: {e:#}");
            if INTERRUPTED.load(Ordering::Relaxed) {
                130
            } else {
                1
            }
        }
    };
    std::process::exit(code);
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Check { case } => {
            let c = tandem::models::load_case(&case)?;
            schedule::preflight::check(&c)?;
            schedule::dem_ranks::check(&c)?;
            schedule::fluid_ranks::check(&c)?;
            schedule::mpi_hosts::check(&c)?;
            println!("{}: ok ({} force models, end time {} s)", case.display(), c.spec.forces.len(), c.spec.coupling.end_time);
            Ok(())
        }
        Command::Study { case, vary, cross, out } => {
            install_signal_handlers();
            let name = tandem::models::load_case(&case)?.spec.case.name;
            let out = out.unwrap_or_else(|| default_out_dir(&format!("study-{name}")));
            let rows = tandem::study::run_study(&case, &vary, &cross, &out, Some(&INTERRUPTED), |l| eprintln!("{l}"))?;
            println!("{}", tandem::study::summary(&rows));
            println!("tandem: study table {}, plot {}", out.join("study.csv").display(), out.join("study.svg").display());
            Ok(())
        }
        Command::Compare { a, b, quantity, tol, rho, dt_dem, up, all_times, out } => {
            for side in [&a, &b] {
                warn_unfinished(side);
            }
            let opts = tandem::compare::Options { quantities: quantity, tolerances: tol, rho, dt_dem, up, all_field_times: all_times };
            let report = tandem::compare::compare(&a, &b, &opts)?;
            print!("{report}");
            let out = out.unwrap_or_else(|| default_out_dir("compare"));
            report.write(&out)?;
            println!("tandem: compare table {}, plots in {}", out.join("compare.csv").display(), out.join("plots").display());
            let failures = report.failures();
            if !failures.is_empty() {
                for f in &failures {
                    eprintln!("tandem: compare: tolerance exceeded: {f}");
                }
                std::process::exit(2);
            }
            Ok(())
        }
        Command::Clump(args) => clump(args),
        Command::DragCfd(args) => drag_cfd(args),
        Command::Calibrate(args) => calibrate(args),
        Command::Verify { case, run_dir } => {
            let c = tandem::models::load_case(&case)?;
            warn_unfinished(&run_dir);
            let verdict = tandem::tutorials::check(&c, &run_dir).ok_or_else(|| anyhow::anyhow!("{}: the case declares no [check]", case.display()))??;
            println!("{verdict}");
            if !verdict.passed() {
                anyhow::bail!("the tutorial's reference check failed");
            }
            Ok(())
        }
        Command::SpoutBed { run_dirs, case, out, until, weighting, front_layer } => {
            if let Some(d) = front_layer.filter(|d| !(*d > 0.0 && d.is_finite())) {
                anyhow::bail!("--front-layer: expected a depth in m > 0 from the front plate, got {d}");
            }
            if run_dirs.is_empty() {
                anyhow::bail!("give one or more run directories");
            }
            let params = match case {
                Some(file) => match tandem::models::load_case(&file)?.spec.check {
                    Some(tandem::case::CheckSpec::SpoutBed(c)) => Some(c),
                    _ => anyhow::bail!("{}: key 'check': expected kind = \"spout_bed\" (the profile's parameters)", file.display()),
                },
                None => None,
            };
            for d in &run_dirs {
                warn_unfinished(d);
            }
            let rows = tandem::tutorials::spout_bed_runs::read_variants(&run_dirs, params.as_ref(), &tandem::tutorials::spout_bed_runs::Overrides { until, weighting, front_layer })?;
            let out = out.unwrap_or_else(|| default_out_dir("spout-bed"));
            tandem::tutorials::spout_bed_runs::write_all(&out, &rows)?;
            print!("{}", tandem::tutorials::spout_bed_runs::table(&rows));
            println!("tandem: profiles {}, {}; runtime table {}", out.join("profiles.svg").display(), out.join("profiles.csv").display(), out.join("runtime.csv").display());
            Ok(())
        }
        Command::Scene { case, json, probe, out: probe_out } => {
            install_signal_handlers();
            let file = if case.is_dir() { case.join("case.toml") } else { case.clone() };
            let case = tandem::models::load_case(&file)?;
            let out = std::env::temp_dir().join(format!("tandem-scene-{}-{}", case.spec.case.name, std::process::id()));
            let opts = RunOptions { scene_only: true, ..RunOptions::new(out.clone(), Some(&INTERRUPTED)) };
            let result = schedule::run_case(&case, &opts, |_: &StepInfo| {});
            let _ = std::fs::remove_dir_all(&out);
            let scene = result?.scene.context("the scene report was not made")?;
            if json {
                println!("{}", serde_json::to_string_pretty(&scene)?);
            } else {
                println!("{scene}");
            }
            if probe {
                let dir = probe_out.unwrap_or_else(|| default_out_dir(&format!("probe-{}", case.spec.case.name)));
                let report = tandem::probe::probe(&file, &dir, Some(&INTERRUPTED), |l| eprintln!("{l}"))?;
                println!("{report}");
            }
            Ok(())
        }
        Command::ImportCfdem { dir, out, ranks } => {
            let imp = tandem::cfdem::import_with(&dir, ranks)?;
            let text = tandem::cfdem::to_toml(&imp)?;
            match out {
                Some(p) => {
                    std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
                    println!("tandem: wrote {}", p.display());
                }
                None => print!("{text}"),
            }
            Ok(())
        }
        Command::Run { case, resume, until, out, plain } => {
            install_signal_handlers();
            let mut progress = tandem::progress::Progress::new(plain);
            if let Some(run_dir) = resume {
                if let Ok((_, _, Some(how))) = tandem::output::liveness::describe(&run_dir) {
                    println!("tandem: {how}");
                }
                let opts = RunOptions::new(run_dir.clone(), Some(&INTERRUPTED));
                let result = schedule::resume_run(&opts, until, |s: &StepInfo| progress.update(s));
                progress.finish();
                let (outcome, case) = result?;
                if let Some(r) = outcome.report.resumed.last() {
                    println!("tandem: resumed from t = {} s (coupling step {})", tandem::output::time_text(r.from_time), r.from_step);
                }
                // The check covers the whole run, as if it had not stopped (check.txt of the
                // part before would otherwise stand for a run that has gone on).
                return finish(outcome, Some(&case));
            }
            let mut imported_toml = None;
            let (case, embedded) = match case {
                Some(path) if path.is_dir() && tandem::cfdem::is_cfdem_case(&path) => {
                    let imp = tandem::cfdem::import(&path)?;
                    println!("tandem: CFDEM case {}: mapped as follows", path.display());
                    for n in &imp.notes {
                        println!("tandem:   {n}");
                    }
                    if path.join("case.toml").is_file() {
                        println!("tandem:   ({} is not used: the CFDEM files are)", path.join("case.toml").display());
                    }
                    imported_toml = Some(tandem::cfdem::to_toml(&imp)?);
                    let file = imp.fluid_dir.join("constant/couplingProperties");
                    let dir = std::fs::canonicalize(&path).unwrap_or(path.clone());
                    {
                        let case = Case::from_spec(imp.spec, &file, &dir)?;
                        tandem::models::check_case(&case)?;
                        (case, false)
                    }
                }
                Some(path) if path.is_dir() && path.join("case.toml").is_file() => (tandem::models::load_case(&path.join("case.toml"))?, false),
                Some(path) if path.is_dir() => {
                    anyhow::bail!(
                        "{}: neither a CFDEM case (CFD/constant/couplingProperties and DEM/) nor a directory holding case.toml",
                        path.display()
                    )
                }
                Some(path) => (tandem::models::load_case(&path)?, false),
                None => {
                    let dir = std::env::temp_dir().join(format!("tandem-default-case-{}", std::process::id()));
                    let file = tandem::embedded::write_default_case(&dir).context("writing the embedded default case")?;
                    println!("tandem: no case given: running the embedded settling-sphere case ({})", file.display());
                    (tandem::models::load_case(&file)?, true)
                }
            };
            let out = out.unwrap_or_else(|| default_out_dir(&case.spec.case.name));
            let opts = RunOptions { on_scene: Some(print_scene_brief), ..RunOptions::new(out, Some(&INTERRUPTED)) };
            let result = schedule::run_case(&case, &opts, |s: &StepInfo| progress.update(s));
            progress.finish();
            if embedded {
                let _ = std::fs::remove_dir_all(&case.dir);
            }
            let outcome = result?;
            if let Some(t) = imported_toml {
                let p = outcome.run_dir.join("case.toml");
                std::fs::write(&p, t).with_context(|| format!("writing {}", p.display()))?;
            }
            finish(outcome, Some(&case))
        }
    }
}

/// Runs `work` (the command) on one thread unless RAYON_NUM_THREADS says otherwise. A coupled
/// run's coupling step has a pool of its own (`coupling.threads`, schedule/coupler_pool.rs: both
/// cores of this machine while the serial codes sleep on their channels, with the other threads
/// kept stealing until the step returns); the history below is of the whole command on rayon's
/// global pool. In a coupled run the peers own the cores outside that step, and rayon's idle
/// workers spinning after each parallel stage took them from LIGGGHTS (ErgunTestMPI serial, idle
/// 2-core machine: 34.3-37.6 s wall with the default pool against 30.5-30.8 s with one thread;
/// the coupling stage itself was no faster). Measured again 2026-12-23 with the void fraction
/// split between threads: 2 threads took the coupling from 0.69-0.80 s to 0.58-0.77 s and cost
/// nothing visible on an idle machine, but on a loaded one the totals scattered by 20 % either
/// way. And 2026-12-24 with the overlapped scheme, three interleaved pairs: 2 threads took the
/// coupling from 0.82-0.87 s to 0.71-0.78 s while the DEM and the channel copies lost 0.7-2.9 s.
///
/// The command runs on the one thread of a pool of its own, so a parallel stage runs in place
/// instead of being handed to a pool thread while the caller sleeps until it is done (two
/// context switches per stage, four stages a step: coupling 0.80-0.88 s -> 0.71-0.88 s over six
/// pairs, the locate stage ~15 % faster). A thread outside it that used rayon would get rayon's
/// global pool, never wait on this one.
fn on_one_coupler_thread_unless_asked<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    /// What the main thread has (Linux's default), for deep case-file parsing and the like.
    const STACK: usize = 8 << 20;
    if std::env::var_os("RAYON_NUM_THREADS").is_some() {
        return work();
    }
    match rayon::ThreadPoolBuilder::new().num_threads(1).stack_size(STACK).thread_name(|_| "tandem".into()).build() {
        Ok(pool) => pool.install(work),
        // No thread to be had: the same work, handed to rayon's global pool stage by stage.
        Err(_) => work(),
    }
}

/// What `tandem run` prints before its first step: the scene's verdict and what calls for action.
fn print_scene_brief(r: &tandem::scene::SceneReport) {
    for l in r.brief() {
        println!("tandem: {l}");
    }
}

fn calibrate(a: CalibrateArgs) -> anyhow::Result<()> {
    use tandem::calibrate::{curve_by_word, fit::FitOptions, CalibrateOptions};
    let curve = curve_by_word(&a.sphere_curve).ok_or_else(|| anyhow::anyhow!("--sphere-curve: expected Clift, Morrison or DallaValle, got '{}'", a.sphere_curve))?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let opt = CalibrateOptions {
        dataset: a.dataset,
        out_dir: a.out.clone(),
        fit: FitOptions { curve, seed: a.seed, particles: a.particles, iterations: a.iterations, polish_iterations: a.polish, starts: a.starts, sphere_weight: a.sphere_weight, ..FitOptions::default() },
        hold_out_shape: a.hold_out_shape,
        hold_out_re: a.hold_out_re,
        command,
        mesh_bias: a.mesh_bias,
        re_range: (a.re_min, a.re_max),
    };
    let c = tandem::calibrate::calibrate(&opt, &|line| eprintln!("{line}"))?;
    print!("{}", c.markdown);
    println!("\nwritten: {}", a.out.display());
    Ok(())
}

fn drag_cfd(a: DragCfdArgs) -> anyhow::Result<()> {
    use tandem::dragcfd::{batch, BatchOptions, CaseSettings, Plan, ShapeSpec, TransientSettings};
    let cwd = std::env::current_dir()?;
    let shapes = a.shapes.iter().map(|w| ShapeSpec::parse(w, &cwd)).collect::<Result<Vec<_>, _>>()?;
    for &re in &a.reynolds {
        anyhow::ensure!(re.is_finite() && re > 0.0, "--re: every Reynolds number must be a finite number > 0, got {re}");
    }
    let settings = CaseSettings {
        cells_per_diameter: a.cells_per_d,
        layers: a.layers,
        domain_widths: a.domain,
        domain_widths_low_re: a.domain_low_re,
        cd_tolerance: a.cd_tolerance,
        max_iterations: a.max_iterations,
        solver: a.solver,
        transient: TransientSettings { span: a.span, average_from: a.average_from, max_courant: a.max_courant, ..TransientSettings::default() },
        ..CaseSettings::default()
    };
    settings.check()?;
    let plan = Plan { shapes, orientations: a.orientations, reynolds: a.reynolds, settings };
    let work = a.work.unwrap_or_else(|| {
        let stem = a.dataset.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "dataset".into());
        a.dataset.with_file_name(format!("{stem}-cases"))
    });
    let opts = BatchOptions { dataset: a.dataset.clone(), work_dir: work, jobs: a.jobs, keep_fields: a.keep_fields };
    let summary = batch::run(&plan, &opts, &|line| eprintln!("{line}"))?;
    println!(
        "{} cases: {} run, {} already done, {} failed, {:.0} s wall; dataset {}",
        summary.planned,
        summary.done.len(),
        summary.skipped,
        summary.failed.len(),
        summary.seconds,
        a.dataset.display()
    );
    for (name, e) in &summary.failed {
        println!("FAILED {name}: {e}");
    }
    anyhow::ensure!(summary.failed.is_empty(), "{} case(s) failed (rerun the same command to retry only those)", summary.failed.len());
    Ok(())
}

/// A run directory whose run.json says "running" although its coupler is gone is reported as
/// such before anything reads its files.
fn warn_unfinished(dir: &std::path::Path) {
    if !dir.join("run.json").is_file() {
        return;
    }
    if let Ok((_, _, Some(how))) = tandem::output::liveness::describe(dir) {
        eprintln!("tandem: warning: {how}");
    }
}

/// What every finished run prints: translations, the summary, warnings, the tutorial check.
fn finish(outcome: schedule::RunOutcome, case: Option<&Case>) -> anyhow::Result<()> {
    {
        {
            if !outcome.report.translations.is_empty() {
                println!("tandem: changes made to the run's copies of the inputs:");
                for t in &outcome.report.translations {
                    println!("tandem:   {t}");
                }
            }
            let r = &outcome.report;
            let w = &r.wall_seconds;
            println!(
                "tandem: {} completed: {} coupling steps to t = {:.4} s, {} spheres, {} cells",
                r.case, r.coupling_steps, r.simulated_time, r.spheres, r.cells
            );
            println!(
                "tandem: wall {:.2} s = setup {:.2} + cfd {:.2} + dem {:.2} + coupling {:.3} + exchange {:.3} (+ other); exchange {:.1} us/step",
                w.total,
                w.setup,
                w.cfd,
                w.dem,
                w.coupling,
                w.exchange,
                r.exchange_per_step * 1e6
            );
            let p = &r.particles;
            if p.outside > 0 || p.lost > 0 {
                println!(
                    "tandem: warning: at the end {} of {} spheres are outside the fluid mesh (they feel no fluid force) and {} were lost from the DEM; per step in series.csv, first occurrences in run.json",
                    p.outside,
                    p.inside + p.outside,
                    p.lost
                );
            }
            if r.spheres == 0 && p.created > 0 {
                println!("tandem: warning: no sphere is left at the end: all {} were lost", p.created);
            }
            println!("tandem: results in {} (run.json, series.csv, particles/, CFD/, DEM/)", outcome.run_dir.display());
            let case = match case {
                Some(c) => c.clone(),
                None => return Ok(()),
            };
            if let Some(verdict) = tandem::tutorials::check(&case, &outcome.run_dir) {
                let verdict = verdict?;
                println!("{verdict}");
                let path = outcome.run_dir.join("check.txt");
                std::fs::write(&path, format!("{verdict}\n")).with_context(|| format!("writing {}", path.display()))?;
                if !verdict.passed() {
                    anyhow::bail!("the tutorial's reference check failed (see {})", path.display());
                }
            }
            Ok(())
        }
    }
}

fn clump(a: ClumpArgs) -> anyhow::Result<()> {
    use tandem::clumps::liggghts::{MassMode, TemplateFix};
    use tandem::clumps::report::{clump_report, ClumpInput};
    use tandem::clumps::shapes::Shape;
    let shape = |shape, s: SizeArgs| ClumpInput::Shape { shape, radius: s.radius, spacing: s.spacing };
    let input = match a.shape {
        ClumpShape::Chain { n, size } => shape(Shape::Chain { n }, size),
        ClumpShape::Cylinder { n, size } => shape(Shape::Cylinder { n }, size),
        ClumpShape::Square { size } => shape(Shape::Square, size),
        ClumpShape::Hexagon { size } => shape(Shape::Hexagon, size),
        ClumpShape::Torus { n, size } => shape(Shape::Torus { n }, size),
        ClumpShape::File { path, scale } => ClumpInput::File { path, scale },
    };
    let (template, description, default_file) = input.load()?;
    let out = a.out.unwrap_or(default_file);
    let fix = a.density.map(|density| TemplateFix {
        fix_id: a.fix_id,
        group: "all".into(),
        seed: a.seed,
        atom_type: a.atom_type,
        multisphere_type: a.multisphere_type,
        ntry: a.ntry,
        file: out.display().to_string(),
        density,
        mass_mode: match a.mass {
            MassArg::UseDensity => MassMode::UseDensity,
            MassArg::UseVolume => MassMode::UseVolume,
            MassArg::MonteCarlo => MassMode::MonteCarlo,
        },
    });
    let mut report = clump_report(&template, &description, fix.as_ref())?;
    if let Some(e) = a.restitution {
        report.restitution = Some((e, tandem::clumps::report::landings(&report.body.template, e)?));
    }
    if let ClumpInput::File { path, .. } = &input {
        if std::fs::canonicalize(path).ok() == std::fs::canonicalize(&out).ok() {
            anyhow::bail!("--out {} is the input file: give another name", out.display());
        }
    }
    report.write(&out).with_context(|| format!("writing {}", out.display()))?;
    println!("tandem: wrote the template {}", out.display());
    print!("{report}");
    Ok(())
}

fn parse_weighting(s: &str) -> Result<tandem::case::ProfileWeighting, String> {
    serde_json::from_value(serde_json::Value::String(s.into())).map_err(|_| format!("expected \"particles\" or \"frames\", got \"{s}\""))
}

fn default_out_dir(name: &str) -> PathBuf {
    let stamp = std::process::Command::new("date")
        .arg("+%Y%m%d-%H%M%S")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| std::process::id().to_string());
    let base = PathBuf::from("runs").join(format!("{name}-{stamp}"));
    let mut p = base.clone();
    let mut i = 1;
    while p.exists() {
        p = PathBuf::from(format!("{}-{i}", base.display()));
        i += 1;
    }
    p
}
