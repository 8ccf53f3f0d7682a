// SPDX-License-Identifier: GPL-3.0-or-later
//! LIGGGHTS on two MPI ranks (`dem.ranks = 2`, the script's `processors 1 2 1`) on the real
//! codes: the same coupled result as the serial run while spheres migrate between the ranks,
//! and for a clump whose spheres sit on both ranks (also with OpenFOAM on two ranks); a grid that does not fit the ranks and a
//! missing mpirun refused before the run; a rank that dies ends the run within seconds naming the rank, and leaves no process
//! and no segment behind.

use std::path::{Path, PathBuf};
use std::time::Duration;
use tandem_tests::*;

/// Four isolated spheres of the settling tutorial, three above the rank split at y = 25 mm
/// (`processors 1 2 1` halves the 50 mm tall box in y, gravity is -y), one below, each in a
/// cell of its own (cells are 2.5 mm: x and z 7 mm apart).
const SPHERES: &str = "create_atoms    1 single 0.0465 0.0262 0.0465 units box
create_atoms    1 single 0.0535 0.0270 0.0465 units box
create_atoms    1 single 0.0465 0.0285 0.0535 units box
create_atoms    1 single 0.0535 0.0240 0.0535 units box";

fn four_spheres(test: &str, end_time: &str, ranks: usize, grid: &str) -> PathBuf {
    let dem_line = if ranks == 1 { "script = \"DEM/in.liggghts\"".to_string() } else { format!("script = \"DEM/in.liggghts\"\nranks = {ranks}") };
    let end = format!("end_time = {end_time}");
    let grid_line = format!("{grid}\natom_style      granular");
    let mut dem_edits = vec![
        ("create_atoms    1 single 0.05 0.025  0.05 units box", SPHERES),
        // the tutorial prints sphere 1's velocity; with several spheres there is no "sphere 1"
        ("variable    vx equal vx[1]\nvariable    vy equal vy[1]\nvariable    vz equal vz[1]", "variable    vx equal 0\nvariable    vy equal 0\nvariable    vz equal 0"),
    ];
    if !grid.is_empty() {
        dem_edits.push(("atom_style      granular", &grid_line));
    }
    settling(test, &[("end_time = 0.15", &end), ("script = \"DEM/in.liggghts\"", &dem_line)], &dem_edits)
}

fn run_ok(case: &Path) -> PathBuf {
    let out = root_of(case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "tandem run failed:\n{t}");
    out
}

/// Every series column of the 2-rank run within `rel` of the column's largest magnitude in the
/// serial run, row by row.
fn assert_columns_agree(header: &[String], serial: &[Vec<f64>], two: &[Vec<f64>], rel: f64) {
    assert_agree_by(header, serial, two, rel, |_, c| serial.iter().map(|r| r[c].abs()).fold(0.0, f64::max));
}

/// As [`assert_columns_agree`], each column within `rel` of `scale(name, column)`.
fn assert_agree_by(header: &[String], serial: &[Vec<f64>], two: &[Vec<f64>], rel: f64, scale: impl Fn(&str, usize) -> f64) {
    for (c, name) in header.iter().enumerate() {
        let scale = scale(name, c);
        for (k, (a, b)) in serial.iter().zip(two).enumerate() {
            assert!((a[c] - b[c]).abs() <= rel * scale, "{name}, row {k}: serial {} vs 2 ranks {}", a[c], b[c]);
        }
    }
}

#[test]
fn two_ranks_give_the_serial_result_while_spheres_migrate() {
    let serial = run_ok(&four_spheres("par-serial", "0.05", 1, ""));
    let two = run_ok(&four_spheres("par-two", "0.05", 2, "processors      1 2 1"));
    let screen = std::fs::read_to_string(two.join("log.liggghts-screen")).unwrap();
    assert!(screen.contains("1 by 2 by 1 MPI processor grid"), "LIGGGHTS did not run on 2 ranks:\n{screen}");
    let (h1, r1) = series(&serial);
    let (h2, r2) = series(&two);
    assert_eq!(h1, h2);
    assert_eq!(r1.len(), 50);
    assert_eq!(r1.len(), r2.len());
    // Migration: the spheres are alike and isolated, so each falls as far as their mean; more
    // than 3 mm takes the two starting at 26.2 and 27.0 mm across the split at 25 mm.
    let y = column(&h1, "x_mean_y");
    assert!(r2[0][y] - r2[r2.len() - 1][y] > 3e-3, "the spheres did not fall far enough to change rank: {} -> {}", r2[0][y], r2[r2.len() - 1][y]);
    // Tolerance: each sphere's DEM arithmetic is the same on any rank (no contacts), the coupler
    // sums a cell's spheres in row order and no two spheres share a cell, and OpenFOAM runs
    // serially in both: nothing is summed in a different order, so the runs agree to rounding
    // of the printed 11 digits (1e-10 of each column's scale).
    assert_columns_agree(&h1, &r1, &r2, 1e-10);
}

#[test]
fn a_grid_that_does_not_fit_the_ranks_is_refused_before_the_run() {
    let case = four_spheres("par-grid", "0.05", 2, "processors      2 2 1");
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success());
    assert!(t.contains("dem.ranks") && t.contains("processors      2 2 1") && t.contains("grid of 4") && t.contains("2 ranks"), "{t}");
    assert!(!out.exists(), "refused before the run: no run directory");
}

#[test]
fn a_missing_mpirun_is_refused_before_the_run() {
    let case = four_spheres("par-mpirun", "0.05", 2, "processors      1 2 1");
    let out = root_of(&case).join("run");
    let (o, t) = run_without_tool(&case, &out, "TANDEM_MPIRUN");
    assert!(!o.status.success());
    assert!(t.contains("mpirun") && t.contains("TANDEM_MPIRUN") && t.contains("openmpi-bin"), "{t}");
    assert!(!out.exists(), "refused before the run: no run directory");
}

/// The clump settling tutorial's cylinder (4 spheres 2 mm apart along z) for 0.1 s, serial or
/// on two ranks split at z = 45 mm (`processors 1 1 2`), without the tutorial's
/// terminal-velocity check (0.1 s is the start of the fall). LIGGGHTS' insert/pack does not
/// insert a clump across a rank boundary, so, as in the spout beds, an init script inserts it
/// serially (its centre within 1 mm of the split: LIGGGHTS places the centre in the insertion
/// box, narrowed here) and writes a restart that the coupled script reads.
fn settling_cylinder(test: &str, ranks: usize) -> PathBuf {
    settling_cylinder_on(test, ranks, 1)
}

/// As [`settling_cylinder`], with OpenFOAM on `fluid_ranks` ranks (decomposed by tandem along
/// y, the fall's axis); every linear solver at SOLVER_TOL, so that runs on other fluid ranks
/// differ by no more than the solvers' stopping error.
fn settling_cylinder_on(test: &str, ranks: usize, fluid_ranks: usize) -> PathBuf {
    let dem = if ranks == 1 { "script = \"DEM/in.coupled\"\ninit_script = \"DEM/in.init\"".to_string() } else { format!("script = \"DEM/in.coupled\"\ninit_script = \"DEM/in.init\"\nranks = {ranks}") };
    let fluid = format!("rho = 1000.0\nranks = {fluid_ranks}");
    let case = tutorial_copy(test, "clumpSettling", "cylinder.toml", &[("end_time = 0.6", "end_time = 0.1"), ("script = \"DEM/in.cylinder\"", &dem), ("particle_vtk_every = 100", "particle_vtk_every = 10"), ("rho = 1000.0", &fluid)]);
    let text = std::fs::read_to_string(&case).unwrap();
    std::fs::write(&case, &text[..text.find("[check]").unwrap()]).unwrap();
    let dem_dir = case.parent().unwrap().join("DEM");
    let tutorial = std::fs::read_to_string(dem_dir.join("in.cylinder")).unwrap();
    let line = |start: &str| tutorial.lines().find(|l| l.starts_with(start)).unwrap_or_else(|| panic!("no '{start}' line in in.cylinder")).to_string();
    let box_at = "region  start block 0.04 0.05 0.375 0.385 0.04 0.05 units box";
    assert!(tutorial.contains(box_at));
    let until_insertion = &tutorial[..tutorial.find("fix     cfd all couple/cfd").unwrap()];
    let init = format!("{}\nfix     ms all multisphere\nrun     1\nwrite_restart   settled.restart\n", until_insertion.replacen(box_at, "region  start block 0.04 0.05 0.375 0.385 0.044 0.046 units box", 1));
    std::fs::write(dem_dir.join("in.init"), init).unwrap();
    let grid = if ranks > 1 { format!("processors      1 1 {ranks}\n") } else { String::new() };
    let coupled = [
        "atom_style      granular\natom_modify     map array sort 0 0\ncommunicate     single vel yes\nboundary        f f f\nnewton          off\nunits           si".to_string(),
        grid,
        "read_restart    settled.restart\nneighbor        0.002 bin\nneigh_modify    delay 0".into(),
        line("fix         m1"), line("fix         m2"), line("fix         m3"), line("fix         m4"),
        line("pair_style"), line("pair_coeff"), line("timestep"), line("fix     ywalls1"), line("fix pts1"),
        "fix     cfd all couple/cfd couple_every 10 mpi\nfix     cfd2 all couple/cfd/force\nfix     ms all multisphere".into(),
        line("fix         gravi"),
        "thermo_style    custom step atoms ke\nthermo          1000\nthermo_modify   lost ignore norm no\nrun     0".into(),
    ]
    .join("\n");
    std::fs::write(dem_dir.join("in.coupled"), coupled + "\n").unwrap();
    tight_solvers(case.parent().unwrap(), SOLVER_TOL);
    case
}

/// Linear-solver tolerance of runs compared with a decomposed fluid (tests/tests/parallel_fluid.rs
/// says why and measures the bound: the solvers' stopping error, 1e6 x the tolerance).
const SOLVER_TOL: f64 = 1e-12;

/// z of every sphere in a particle VTK file of a run.
fn sphere_z(vtk: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(vtk).unwrap();
    let mut lines = text.lines().skip_while(|l| !l.starts_with("POINTS "));
    let n: usize = lines.next().unwrap().split_whitespace().nth(1).unwrap().parse().unwrap();
    lines.take(n).map(|l| l.split_whitespace().nth(2).unwrap().parse().unwrap()).collect()
}

/// A clump whose spheres sit on both ranks (and its body on one of them) is coupled as in the
/// serial run: the coupler joins the ranks' spheres and the clump rows one rank gathers
/// through LIGGGHTS' data coupling, and the per-sphere forces it writes back to each rank sum
/// to the same body force.
#[test]
fn a_clump_split_across_two_ranks_settles_as_in_the_serial_run() {
    let serial = run_ok(&settling_cylinder("par-clump-serial", 1));
    let two = run_ok(&settling_cylinder("par-clump-two", 2));
    let screen = std::fs::read_to_string(two.join("log.liggghts-screen")).unwrap();
    assert!(screen.contains("1 by 1 by 2 MPI processor grid"), "LIGGGHTS did not run on 2 ranks:\n{screen}");
    let mut files: Vec<PathBuf> = std::fs::read_dir(two.join("particles")).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    let z = sphere_z(files.last().unwrap());
    assert_eq!(z.len(), 4, "{z:?}");
    assert!(z.iter().any(|&z| z < 0.045) && z.iter().any(|&z| z > 0.045), "the clump's spheres are not on both sides of the rank split at z = 45 mm: {z:?}");
    let (h1, r1) = series(&serial);
    let (h2, r2) = series(&two);
    assert_eq!(h1, h2);
    assert_eq!(r1.len(), 100);
    assert_eq!(r1.len(), r2.len());
    let vy = column(&h1, "v_mean_y");
    assert!(r1[r1.len() - 1][vy] < -0.05, "the clump did not fall: v_y = {}", r1[r1.len() - 1][vy]);
    // Tolerance: LIGGGHTS sums a body's sphere forces across the ranks in another order than
    // serially and the two runs derive the clump's angular velocity and orientation by
    // different (equivalent) arithmetic (principal axes and angular momentum on two ranks): a
    // few ulps per step, which this smooth fall does not amplify; 1e-9 of each column's scale
    // is that with a margin of ~10^4, and far below any physical difference (a force written
    // to the wrong sphere or lost on one rank changes v_y by percents).
    assert_columns_agree(&h1, &r1, &r2, 1e-9);
}

/// The split clump with OpenFOAM decomposed as well (dem.ranks = fluid.ranks = 2): the
/// coupler maps the fluid ranks' cells and joins the DEM ranks' spheres and clump rows at once,
/// and the fall is the serial one within the decomposed solvers' stopping error (the bound of
/// tests/tests/parallel_fluid.rs: 1e6 x the solver tolerance of each column's scale).
#[test]
fn a_split_clump_in_a_decomposed_fluid_settles_as_in_the_serial_run() {
    let serial = run_ok(&settling_cylinder_on("par-clump-fluid-serial", 1, 1));
    let both = run_ok(&settling_cylinder_on("par-clump-fluid-both", 2, 2));
    let screen = std::fs::read_to_string(both.join("log.liggghts-screen")).unwrap();
    assert!(screen.contains("1 by 1 by 2 MPI processor grid"), "LIGGGHTS did not run on 2 ranks:\n{screen}");
    let log = std::fs::read_to_string(both.join("log.tandemPisoFoam")).unwrap();
    assert!(log.contains("nProcs : 2"), "OpenFOAM did not run on 2 ranks:\n{log}");
    let (h1, r1) = series(&serial);
    let (h2, r2) = series(&both);
    assert_eq!(h1, h2);
    assert_eq!((r1.len(), r2.len()), (100, 100));
    let vy = column(&h1, "v_mean_y");
    assert!(r2[r2.len() - 1][vy] < -0.05, "the clump did not fall: v_y = {}", r2[r2.len() - 1][vy]);
    // A vector's components are judged against the vector (v_x stays at round-off, ~1e-20 m/s).
    assert_agree_by(&h1, &r1, &r2, 1e6 * SOLVER_TOL, |name, _| quantity_scale(&h1, &r1, name));
}

/// Pid of the bridge process of MPI rank `rank` in the run in `out` (both ranks have the same
/// command line; the launcher's environment says which is which).
fn rank_pid(out: &Path, rank: usize) -> u32 {
    let want = format!("OMPI_COMM_WORLD_RANK={rank}");
    let pids: Vec<u32> = processes_with(out.to_str().unwrap())
        .into_iter()
        .filter(|p| std::fs::read(format!("/proc/{p}/cmdline")).is_ok_and(|c| String::from_utf8_lossy(&c).starts_with(bin("liggghts-bridge").to_str().unwrap())))
        .filter(|p| std::fs::read(format!("/proc/{p}/environ")).is_ok_and(|e| e.split(|b| *b == 0).any(|v| v == want.as_bytes())))
        .collect();
    assert_eq!(pids.len(), 1, "expected one bridge of rank {rank}, found {pids:?}");
    pids[0]
}

#[test]
fn a_dying_rank_ends_the_run_naming_it_and_leaves_nothing_behind() {
    let case = four_spheres("par-kill", "60.0", 2, "processors      1 2 1");
    let out = root_of(&case).join("run");
    let mut run = start(&case, &out);
    let tandem_pid = run.child.id();
    wait_for_rows(&out, 10);
    let victim = rank_pid(&out, 1);
    let err = kill_and_expect_failure(&mut run, victim, Duration::from_secs(8), "a LIGGGHTS rank");
    assert!(err.contains("LIGGGHTS (liggghts-bridge), MPI rank "), "message does not name the code and a rank:\n{err}");
    // mpirun's own note, in the log tail the message shows, names the rank that died first.
    assert!(err.contains("rank 1"), "message does not name rank 1:\n{err}");
    assert_failed_and_nothing_left(&out, tandem_pid);
}
