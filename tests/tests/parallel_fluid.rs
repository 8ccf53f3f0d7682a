// SPDX-License-Identifier: GPL-3.0-or-later
//! OpenFOAM on two MPI ranks (`fluid.ranks = 2`, decomposePar in the run copy, tandemPisoFoam
//! -parallel with a channel per rank) on the real codes: the packed bed reproduces the serial
//! coupled series and pressure field within the linear solvers' stopping error; with LIGGGHTS on
//! two ranks as well (the ranks of the two codes are independent) the settling spheres do too;
//! the run directory reads as a serial run's (reconstructPar, no processor*/ left); a killed
//! decomposed run resumes. Bad input: a
//! decomposeParDict for another rank count and a missing decomposePar are refused before the
//! run; a fluid rank that dies ends the run naming the rank, and leaves nothing behind.
//!
//! Why the runs differ at all, and the bound: the coupler maps each rank's cells exactly
//! (cellProcAddressing; unit-tested bit for bit in coupling/decomposed.rs), but decomposed
//! OpenFOAM takes another Krylov path to each linear solution (DIC/DILU preconditioners act per
//! subdomain, reductions sum in another order), and every solve stops once its normalised
//! residual is below `tolerance`. So the two runs differ by the solvers' stopping error, which
//! scales with the tolerance: measured on this packed bed (20 steps), relative to each quantity's
//! scale, 3.3e-4 (sphere velocity) and 6e-3 (pressure field) at the tutorial's solver settings
//! (p 1e-6, U 1e-5, relTol 0.1) and 4.9e-9 and 3.2e-8 at tolerance 1e-12, relTol 0: a factor 3e2..3e4 on
//! the tolerance at both ends, the larger for the pressure field (the Poisson matrix amplifies
//! residual into error most). The tests run at tolerance 1e-12 and allow 1e6 x 1e-12 = 1e-6:
//! the largest measured factor with 30x headroom. A mapping error (a cell's value in another
//! cell) shows as differences of order one.

use std::path::{Path, PathBuf};
use std::time::Duration;
use tandem_tests::*;

/// Linear-solver tolerance of the comparisons (see the module note).
const SOLVER_TOL: f64 = 1e-12;
/// Measured (rel. difference / tolerance) <= 3e4 on the packed bed; 30x headroom.
const BOUND: f64 = 1e6 * SOLVER_TOL;

/// `case_file` without its [check] (these runs are cut short; the tutorial's check is not theirs).
fn without_check(case_file: &Path) {
    let text = std::fs::read_to_string(case_file).unwrap();
    if let Some(at) = text.find("\n[check]") {
        std::fs::write(case_file, &text[..at + 1]).unwrap();
    }
}

/// The CI packed bed (4000 spheres), 20 coupling steps, every solver at SOLVER_TOL.
fn packed_bed(test: &str, fluid_ranks: usize) -> PathBuf {
    let ranks = format!("rho = 10.0\nranks = {fluid_ranks}");
    let edits: Vec<(&str, &str)> = if fluid_ranks == 1 { vec![("end_time = 0.1\n", "end_time = 0.01\n")] } else { vec![("end_time = 0.1\n", "end_time = 0.01\n"), ("rho = 10.0", &ranks)] };
    let case = tutorial_copy(test, "packedBed", "ci.toml", &edits);
    without_check(&case);
    tight_solvers(case.parent().unwrap(), SOLVER_TOL);
    case
}

/// Four isolated spheres of the settling tutorial (as in parallel_dem.rs: three above the DEM
/// rank split at y = 25 mm, which is also where `simple` cuts the fluid mesh's longest axis).
fn four_spheres(test: &str, end_time: &str, fluid_ranks: usize, dem_ranks: usize) -> PathBuf {
    const SPHERES: &str = "create_atoms    1 single 0.0465 0.0262 0.0465 units box
create_atoms    1 single 0.0535 0.0270 0.0465 units box
create_atoms    1 single 0.0465 0.0285 0.0535 units box
create_atoms    1 single 0.0535 0.0240 0.0535 units box";
    let end = format!("end_time = {end_time}");
    let fluid = format!("rho = 10.0\nranks = {fluid_ranks}");
    let dem = format!("script = \"DEM/in.liggghts\"\nranks = {dem_ranks}");
    let grid = if dem_ranks == 1 { "atom_style      granular".to_string() } else { "processors      1 2 1\natom_style      granular".to_string() };
    let case = settling(
        test,
        &[("end_time = 0.15", &end), ("rho = 10.0", &fluid), ("script = \"DEM/in.liggghts\"", &dem)],
        &[
            ("create_atoms    1 single 0.05 0.025  0.05 units box", SPHERES),
            ("variable    vx equal vx[1]\nvariable    vy equal vy[1]\nvariable    vz equal vz[1]", "variable    vx equal 0\nvariable    vy equal 0\nvariable    vz equal 0"),
            ("atom_style      granular", &grid),
        ],
    );
    tight_solvers(case.parent().unwrap(), SOLVER_TOL);
    case
}

fn run_ok(case: &Path) -> PathBuf {
    let out = root_of(case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "tandem run failed:\n{t}");
    out
}

fn assert_series_agree(serial: &Path, parallel: &Path, rows: usize) {
    let (h1, r1) = series(serial);
    let (h2, r2) = series(parallel);
    assert_eq!(h1, h2);
    assert_eq!(r1.len(), rows);
    assert_eq!(r2.len(), rows);
    for (c, name) in h1.iter().enumerate() {
        let s = quantity_scale(&h1, &r1, name);
        for (k, (a, b)) in r1.iter().zip(&r2).enumerate() {
            assert!((a[c] - b[c]).abs() <= BOUND * s, "{name}, row {k}: serial {:e} vs decomposed {:e} (scale {s:e}, bound {BOUND:e} of it)", a[c], b[c]);
        }
    }
}

#[test]
fn a_decomposed_packed_bed_reproduces_the_serial_run() {
    let serial = run_ok(&packed_bed("pf-bed-serial", 1));
    let two = run_ok(&packed_bed("pf-bed-two", 2));
    let log = std::fs::read_to_string(two.join("log.tandemPisoFoam")).unwrap();
    assert!(log.contains("nProcs : 2") && log.contains("-parallel"), "OpenFOAM did not run on 2 ranks:\n{log}");
    let r = report(&two);
    let notes = r["translations"].to_string();
    assert!(notes.contains("decomposed with method simple"), "run.json does not say how the fluid was decomposed: {notes}");
    assert_series_agree(&serial, &two, 20);

    // The run directory is a serial run's: the reconstructed pressure field next to the serial one.
    let fluid = two.join("CFD");
    assert!(!fluid.join("processor0").exists() && !fluid.join("processor1").exists(), "processor*/ left in {}", fluid.display());
    let p1 = field_numbers(&serial.join("CFD/0.01/p"));
    let p2 = field_numbers(&fluid.join("0.01/p"));
    assert_eq!(p1.len(), 4608, "the serial mesh's cells");
    assert_eq!(p1.len(), p2.len());
    let s = p1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, (a, b)) in p1.iter().zip(&p2).enumerate() {
        assert!((a - b).abs() <= BOUND * s, "p of cell {i}: serial {a:e} vs reconstructed {b:e} (scale {s:e})");
    }
    // The pressure probes (written by the master rank, at 17 digits) agree as the fields do.
    let probes = |out: &Path| -> Vec<Vec<f64>> {
        let text = std::fs::read_to_string(out.join("CFD/postProcessing/probes/0/p")).unwrap();
        text.lines().filter(|l| !l.starts_with('#')).map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect()).collect()
    };
    let (q1, q2) = (probes(&serial), probes(&two));
    assert_eq!(q1.len(), 20);
    assert_eq!(q1.len(), q2.len());
    let s = q1.iter().flat_map(|r| r[1..].iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (a, b)) in q1.iter().zip(&q2).enumerate() {
        assert_eq!(a[0], b[0], "probe times differ at row {k}");
        for (x, y) in a[1..].iter().zip(&b[1..]) {
            assert!((x - y).abs() <= BOUND * s, "probe p at t = {}: serial {x:e} vs decomposed {y:e} (scale {s:e})", a[0]);
        }
    }
}

#[test]
fn fluid_and_dem_ranks_are_independent() {
    let serial = run_ok(&four_spheres("pf-both-serial", "0.03", 1, 1));
    let both = run_ok(&four_spheres("pf-both-two", "0.03", 2, 2));
    let screen = std::fs::read_to_string(both.join("log.liggghts-screen")).unwrap();
    assert!(screen.contains("1 by 2 by 1 MPI processor grid"), "LIGGGHTS did not run on 2 ranks:\n{screen}");
    let log = std::fs::read_to_string(both.join("log.tandemPisoFoam")).unwrap();
    assert!(log.contains("nProcs : 2"), "OpenFOAM did not run on 2 ranks:\n{log}");
    assert_series_agree(&serial, &both, 30);
}

#[test]
fn a_decomposition_for_other_ranks_is_refused_before_the_run() {
    let case = four_spheres("pf-dict", "0.03", 2, 1);
    let dict = case.parent().unwrap().join("CFD/system/decomposeParDict");
    std::fs::write(&dict, "FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }\nnumberOfSubdomains 3;\nmethod simple;\nsimpleCoeffs { n (1 3 1); delta 0.001; }\n").unwrap();
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success());
    assert!(t.contains("fluid.ranks") && t.contains("numberOfSubdomains 3") && t.contains("expected 2") && t.contains(dict.to_str().unwrap()), "{t}");
    assert!(!out.exists(), "refused before the run: no run directory");
}

#[test]
fn a_missing_decompose_par_is_refused_before_the_run() {
    let case = four_spheres("pf-nodecompose", "0.03", 2, 1);
    let out = root_of(&case).join("run");
    let (o, t) = run_without_tool(&case, &out, "TANDEM_DECOMPOSEPAR");
    assert!(!o.status.success());
    assert!(t.contains("decomposePar") && t.contains("TANDEM_DECOMPOSEPAR") && t.contains("openfoam"), "{t}");
    assert!(!out.exists(), "refused before the run: no run directory");
}

/// Pid of the tandemPisoFoam process of MPI rank `rank` in the run in `out`.
fn fluid_rank_pid(out: &Path, rank: usize) -> u32 {
    let want = format!("OMPI_COMM_WORLD_RANK={rank}");
    let solver = repo_root().join("build/bin/tandemPisoFoam");
    let pids: Vec<u32> = processes_with(out.to_str().unwrap())
        .into_iter()
        .filter(|p| std::fs::read(format!("/proc/{p}/cmdline")).is_ok_and(|c| String::from_utf8_lossy(&c).starts_with(solver.to_str().unwrap())))
        .filter(|p| std::fs::read(format!("/proc/{p}/environ")).is_ok_and(|e| e.split(|b| *b == 0).any(|v| v == want.as_bytes())))
        .collect();
    assert_eq!(pids.len(), 1, "expected one tandemPisoFoam of rank {rank}, found {pids:?}");
    pids[0]
}

#[test]
fn a_dying_fluid_rank_ends_the_run_naming_it_and_leaves_nothing_behind() {
    let case = four_spheres("pf-kill", "60.0", 2, 1);
    let out = root_of(&case).join("run");
    let mut run = start(&case, &out);
    let tandem_pid = run.child.id();
    wait_for_rows(&out, 10);
    let victim = fluid_rank_pid(&out, 1);
    let err = kill_and_expect_failure(&mut run, victim, Duration::from_secs(8), "an OpenFOAM rank");
    assert!(err.contains("OpenFOAM (tandemPisoFoam), MPI rank 1 of 2 died"), "message does not name the code and the rank:\n{err}");
    // mpirun's note in the log tail gives the rank's exit status.
    assert!(err.contains("signal 9"), "message does not give the exit status:\n{err}");
    assert!(err.contains("last lines of "), "message has no log tail:\n{err}");
    assert_failed_and_nothing_left(&out, tandem_pid);
}

/// As tests/tests/resume.rs, decomposed: the resume state's fluid time directory is in
/// processor*/ when the coupler is killed; `--resume` reconstructs it and decomposes again.
/// Tolerance: series.csv (10 significant digits) byte for byte, as for the serial resume. The
/// final fields are not bit for bit (the serial resume's are): they differ by a few units in
/// the last place (measured: U and phi 2e-16, p 8e-15 of the field's scale); the cause is not
/// found (the restart's fields round-trip exactly at 17 digits; suspect: processor-patch values
/// at the restart). Bound: 1e-13 of each field's scale, ~10x the largest measured.
#[test]
fn a_killed_decomposed_run_resumes() {
    let case = settling(
        "pf-resume",
        &[("rho = 10.0", "rho = 10.0\nranks = 2"), ("[[forces]]\nmodel = \"Archimedes\"", "[[forces]]\nmodel = \"Archimedes\"\n\n[[forces]]\nmodel = \"virtualMassForce\"")],
        &[],
    );
    let root = root_of(&case);
    let (whole, cut) = (root.join("whole"), root.join("cut"));
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", whole.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");

    // The fluid writes every 0.05 s (50 steps): kill after the first state, before the end.
    let mut b = start(&case, &cut);
    let coupler = b.child.id();
    wait_for_rows(&cut, 60);
    // SAFETY: plain kill(2) of our own child.
    assert_eq!(unsafe { libc::kill(coupler as i32, libc::SIGKILL) }, 0);
    let (status, _) = wait_exit(&mut b.child, Duration::from_secs(20));
    assert!(!status.success());
    let killed_at = series_rows(&cut);
    assert!((60..150).contains(&killed_at), "killed after {killed_at} steps");
    std::thread::sleep(Duration::from_millis(300));
    assert!(processes_with(cut.to_str().unwrap()).is_empty(), "every rank dies with its coupler");
    assert_eq!(report(&cut)["resume_point"]["coupling_steps"], 50);
    assert!(cut.join("CFD/processor0/0.05").is_dir() && !cut.join("CFD/0.05").exists(), "the state's fluid time is still decomposed");

    // A killed coupler cannot tidy up: its ranks' Open MPI files stay in its scratch directory
    // until the next run of tandem removes what dead couplers left.
    let (o, t) = run(&["run", "--resume", cut.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "resume failed:\n{t}");
    let left = segments_of(coupler);
    assert!(left.is_empty(), "the killed coupler's shared memory outlived the next run: {left:?}");
    let mpi = open_mpi_files_of(&cut);
    assert!(mpi.is_empty(), "Open MPI files outside tandem's scratch directories: {mpi:?}");
    let r = report(&cut);
    assert_eq!(r["status"], "completed");
    assert_eq!(r["coupling_steps"], 150);
    assert!(!cut.join("CFD/processor0").exists(), "processor*/ left after the resumed run");
    let series = |d: &Path| std::fs::read_to_string(d.join("series.csv")).unwrap();
    assert_eq!(series(&whole), series(&cut), "series.csv differs after resuming");
    for field in ["U", "p", "phi", "voidfraction"] {
        let (a, b) = (field_numbers(&whole.join("CFD/0.15").join(field)), field_numbers(&cut.join("CFD/0.15").join(field)));
        assert_eq!(a.len(), b.len(), "CFD/0.15/{field}: sizes differ");
        let s = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!((x - y).abs() <= 1e-13 * s, "CFD/0.15/{field}, value {i}: uninterrupted {x:e} vs resumed {y:e} (scale {s:e})");
        }
    }
}

/// Every number of the internalField of an ascii field file (scalars, or vector components in order).
fn field_numbers(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let at = text.find("internalField").unwrap_or_else(|| panic!("{}: no internalField", path.display()));
    let end = text[at..].find("boundaryField").map_or(text.len(), |e| at + e);
    let body = &text[at..end];
    let open = body.find('(').unwrap_or_else(|| panic!("{}: internalField is not a list", path.display()));
    let close = body.rfind(')').unwrap();
    body[open + 1..close].split(|c: char| c.is_whitespace() || c == '(' || c == ')').filter(|t| !t.is_empty()).map(|t| t.parse().unwrap()).collect()
}
