// SPDX-License-Identifier: GPL-3.0-or-later
//! The OpenFOAM dictionaries of a fixed-particle drag case (v1912): blockMesh background cube,
//! snappyHexMesh around the spheres' STL, simpleFoam (steady, laminar, SIMPLEC, linearUpwind)
//! or pimpleFoam (transient, laminar, PISO, backward in time, LUST, Courant-limited step), one
//! `forces` object per sphere, a `forceCoeffs` object over all spheres and, when steady, a
//! `runTimeControl` that ends the run when Cd has settled.
//!
//! Flow along +x: uniform inlet at x-min, pressure outlet at x-max, slip side walls.

use std::f64::consts::PI;
use std::fmt::Write as _;

use super::body::{sphere_patch, PlacedBody};
use super::settings::{CaseSettings, FlowSolver, MeshPlan};

/// Inflow speed, m/s (the case is built in units where U = 1 and d_s = 1).
pub const U_INF: f64 = 1.0;

/// Name of the forceCoeffs object (its Cd drives the stop) and prefix of the per-sphere ones.
pub const COEFFS: &str = "coeffs";
pub const FORCES_PREFIX: &str = "forces_";

fn header(class: &str, object: &str, location: &str) -> String {
    format!(
        "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class {class};\n    location \"{location}\";\n    object {object};\n}}\n\n"
    )
}

/// Every file of the case as (relative path, text); the STL is written separately.
pub fn case_files(body: &PlacedBody, plan: &MeshPlan, s: &CaseSettings, re: f64, cd_scale: f64) -> Vec<(String, String)> {
    let nu = U_INF * body.d_v / re;
    let patches: Vec<String> = (0..body.centres.len()).map(sphere_patch).collect();
    vec![
        ("system/blockMeshDict".into(), block_mesh(plan)),
        ("system/snappyHexMeshDict".into(), snappy(body, plan, s, &patches)),
        ("system/meshQualityDict".into(), header("dictionary", "meshQualityDict", "system") + "#includeEtc \"caseDicts/meshQualityDict\"\n"),
        ("system/controlDict".into(), control(body, s, &patches, cd_scale)),
        ("system/fvSchemes".into(), schemes(s.solver)),
        ("system/fvSolution".into(), solution(s.solver)),
        ("constant/transportProperties".into(), header("dictionary", "transportProperties", "constant") + &format!("transportModel Newtonian;\nnu {nu:.12e};\n")),
        ("constant/turbulenceProperties".into(), header("dictionary", "turbulenceProperties", "constant") + "simulationType laminar;\n"),
        ("0/U".into(), field_u()),
        ("0/p".into(), field_p()),
    ]
}

fn block_mesh(p: &MeshPlan) -> String {
    let a = 0.5 * p.width;
    let mut t = header("dictionary", "blockMeshDict", "system");
    let _ = write!(
        t,
        "convertToMeters 1;\nvertices\n(\n    ({m} {m} {m}) ({a} {m} {m}) ({a} {a} {m}) ({m} {a} {m})\n    ({m} {m} {a}) ({a} {m} {a}) ({a} {a} {a}) ({m} {a} {a})\n);\n\
         blocks ( hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 1 1) );\nedges ();\n\
         boundary\n(\n    inlet {{ type patch; faces ((0 4 7 3)); }}\n    outlet {{ type patch; faces ((1 2 6 5)); }}\n\
             sides {{ type patch; faces ((0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)); }}\n);\nmergePatchPairs ();\n",
        m = -a,
        n = p.cells
    );
    t
}

fn snappy(body: &PlacedBody, p: &MeshPlan, s: &CaseSettings, patches: &[String]) -> String {
    let mut t = header("dictionary", "snappyHexMeshDict", "system");
    let regions: String = patches.iter().map(|n| format!("            {n} {{ name {n}; }}\n")).collect();
    let bands: String = p.bands.iter().map(|(d, l)| format!("({d:.9} {l}) ")).collect();
    // A fluid point off every face and every sphere: far out along an irrational direction.
    let q = 0.5 * p.width;
    #[allow(clippy::approx_constant)] // an irrational direction, not 1/pi
    let inside = [0.6180339 * q, 0.4142135 * q, 0.3183098 * q];
    let lvl = p.surface_level;
    let _ = write!(
        t,
        "castellatedMesh true;\nsnap true;\naddLayers {layers_on};\n\
         geometry\n{{\n    particle.stl\n    {{\n        type triSurfaceMesh;\n        name particle;\n        regions\n        {{\n{regions}        }}\n    }}\n}}\n\
         castellatedMeshControls\n{{\n    maxLocalCells 5000000;\n    maxGlobalCells 20000000;\n    minRefinementCells 0;\n    maxLoadUnbalance 0.1;\n    nCellsBetweenLevels 3;\n    features ();\n\
             refinementSurfaces\n    {{\n        particle\n        {{\n            level ({lvl} {lvl});\n            patchInfo {{ type wall; }}\n        }}\n    }}\n    resolveFeatureAngle 30;\n\
             refinementRegions\n    {{\n        particle\n        {{\n            mode distance;\n            levels ({bands});\n        }}\n    }}\n\
             locationInMesh ({:.9} {:.9} {:.9});\n    allowFreeStandingZoneFaces true;\n}}\n\
         snapControls\n{{\n    nSmoothPatch 3;\n    tolerance 2.0;\n    nSolveIter 100;\n    nRelaxIter 5;\n    nFeatureSnapIter 10;\n    implicitFeatureSnap true;\n    explicitFeatureSnap false;\n    multiRegionFeatureSnap false;\n}}\n\
         addLayersControls\n{{\n    relativeSizes true;\n    layers\n    {{\n        \"sphere.*\" {{ nSurfaceLayers {nl}; }}\n    }}\n    expansionRatio 1.2;\n    finalLayerThickness 0.5;\n    minThickness 0.1;\n    nGrow 0;\n\
             featureAngle 130;\n    slipFeatureAngle 30;\n    nRelaxIter 5;\n    nSmoothSurfaceNormals 1;\n    nSmoothNormals 3;\n    nSmoothThickness 10;\n    maxFaceThicknessRatio 0.5;\n\
             maxThicknessToMedialRatio 0.3;\n    minMedialAxisAngle 90;\n    nBufferCellsNoExtrude 0;\n    nLayerIter 50;\n}}\n\
         meshQualityControls\n{{\n    #include \"meshQualityDict\"\n    nSmoothScale 4;\n    errorReduction 0.75;\n}}\n\
         writeFlags ();\nmergeTolerance 1e-6;\n",
        inside[0],
        inside[1],
        inside[2],
        layers_on = if s.layers > 0 { "true" } else { "false" },
        nl = s.layers,
    );
    let _ = body;
    t
}

fn control(body: &PlacedBody, s: &CaseSettings, patches: &[String], cd_scale: f64) -> String {
    let mut t = header("dictionary", "controlDict", "system");
    let area = 0.25 * PI * body.d_v * body.d_v;
    match s.solver {
        FlowSolver::SteadyLaminar => {
            let _ = write!(
                t,
                "application simpleFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {max};\ndeltaT 1;\n\
                 writeControl timeStep;\nwriteInterval {max};\n",
                max = s.max_iterations
            );
        }
        FlowSolver::TransientLaminar => {
            // The first step at a quarter of the surface cells' Courant limit: the impulsive
            // start's pressure pulse; the step then grows to maxCo.
            let _ = write!(
                t,
                "application pimpleFoam;\nstartFrom startTime;\nstartTime 0;\nstopAt endTime;\nendTime {end:.9};\ndeltaT {dt:.9e};\n\
                 adjustTimeStep yes;\nmaxCo {co};\nwriteControl runTime;\nwriteInterval {end:.9};\n",
                end = transient_end(body, s),
                dt = 0.25 * s.transient.max_courant / (f64::from(s.cells_per_diameter) * U_INF),
                co = s.transient.max_courant,
            );
        }
    }
    let _ = write!(
        t,
        "purgeWrite 0;\nwriteFormat binary;\nwritePrecision 10;\nwriteCompression off;\n\
         timeFormat general;\ntimePrecision 9;\nrunTimeModifiable false;\n\nfunctions\n{{\n"
    );
    for name in patches {
        let _ = write!(
            t,
            "    {FORCES_PREFIX}{name}\n    {{\n        type forces;\n        libs (\"libforces.so\");\n        writeControl timeStep;\n        writeInterval 1;\n        log false;\n\
                     patches ({name});\n        rho rhoInf;\n        rhoInf 1;\n        CofR (0 0 0);\n    }}\n"
        );
    }
    let all = patches.join(" ");
    let _ = write!(
        t,
        "    {COEFFS}\n    {{\n        type forceCoeffs;\n        libs (\"libforces.so\");\n        writeControl timeStep;\n        writeInterval 1;\n        log false;\n\
                 patches ({all});\n        rho rhoInf;\n        rhoInf 1;\n        CofR (0 0 0);\n        liftDir (0 0 1);\n        dragDir (1 0 0);\n        pitchAxis (0 1 0);\n\
                 magUInf {U_INF};\n        lRef {dv:.12e};\n        Aref {area:.12e};\n    }}\n",
        dv = body.d_v,
    );
    if s.solver == FlowSolver::TransientLaminar {
        t.push_str("}\n");
        return t;
    }
    let _ = write!(
        t,
        "    settled\n    {{\n        type runTimeControl;\n        libs (\"libutilityFunctionObjects.so\");\n        conditions\n        {{\n            cd\n            {{\n\
                         type average;\n                functionObject {COEFFS};\n                fields (Cd);\n                tolerance {tol:.6e};\n\
                         window {win};\n                windowType approximate;\n            }}\n        }}\n        satisfiedAction end;\n    }}\n}}\n",
        tol = s.cd_tolerance * cd_scale,
        win = s.cd_window,
    );
    t
}

/// The end of a transient run: the span in body extents / U.
pub fn transient_end(body: &PlacedBody, s: &CaseSettings) -> f64 {
    s.transient.span * body.extent / U_INF
}

fn schemes(solver: FlowSolver) -> String {
    // Steady: bounded linearUpwind with a limited gradient (robust while unconverged);
    // transient: second-order backward differences and LUST (3/4 linear, 1/4 linearUpwind)
    // with the plain gradient, far less dissipative: at d/16 the sphere's time-averaged Cd is
    // +4 % (Re 300) and +18 % (Re 1000) above Clift with it, +10 % and +26 % with the steady
    // scheme (docs/results/dragcfd.md).
    let (ddt, div, grad_u) = match solver {
        FlowSolver::SteadyLaminar => ("steadyState", "bounded Gauss linearUpwind grad(U)", "cellLimited Gauss linear 1"),
        FlowSolver::TransientLaminar => ("backward", "Gauss LUST grad(U)", "Gauss linear"),
    };
    header("dictionary", "fvSchemes", "system")
        + &format!("ddtSchemes {{ default {ddt}; }}\n")
        + &format!("gradSchemes {{ default Gauss linear; grad(U) {grad_u}; }}\n")
        + &format!("divSchemes\n{{\n    default none;\n    div(phi,U) {div};\n    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}}\n")
        + "\
           laplacianSchemes { default Gauss linear limited corrected 0.5; }\n\
           interpolationSchemes { default linear; }\n\
           snGradSchemes { default limited corrected 0.5; }\n\
           wallDist { method meshWave; }\n"
}

fn solution(solver: FlowSolver) -> String {
    let body = match solver {
        FlowSolver::SteadyLaminar => {
            "solvers\n{\n    p { solver GAMG; smoother GaussSeidel; tolerance 1e-8; relTol 0.05; }\n\
                 U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-9; relTol 0.1; }\n}\n\
             SIMPLE\n{\n    nNonOrthogonalCorrectors 1;\n    consistent yes;\n    residualControl { p 1e-6; U 1e-7; }\n}\n\
             relaxationFactors\n{\n    equations { U 0.9; }\n    fields { p 1; }\n}\n"
        }
        // PISO (one outer corrector, two pressure corrections): the Courant limit keeps the
        // step small enough that outer iterations would buy nothing.
        FlowSolver::TransientLaminar => {
            "solvers\n{\n    p { solver GAMG; smoother GaussSeidel; tolerance 1e-7; relTol 0.01; }\n\
                 pFinal { solver GAMG; smoother GaussSeidel; tolerance 1e-7; relTol 0; }\n\
                 \"(U|UFinal)\" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0; }\n}\n\
             PIMPLE\n{\n    nOuterCorrectors 1;\n    nCorrectors 2;\n    nNonOrthogonalCorrectors 1;\n    momentumPredictor yes;\n}\n"
        }
    };
    header("dictionary", "fvSolution", "system") + body
}

fn field_u() -> String {
    header("volVectorField", "U", "0")
        + &format!(
            "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform ({U_INF} 0 0);\nboundaryField\n{{\n\
                 inlet {{ type fixedValue; value uniform ({U_INF} 0 0); }}\n\
                 outlet {{ type inletOutlet; inletValue uniform (0 0 0); value uniform ({U_INF} 0 0); }}\n\
                 sides {{ type slip; }}\n    \"sphere.*\" {{ type noSlip; }}\n}}\n"
        )
}

fn field_p() -> String {
    header("volScalarField", "p", "0")
        + "dimensions [0 2 -2 0 0 0 0];\ninternalField uniform 0;\nboundaryField\n{\n\
               inlet { type zeroGradient; }\n    outlet { type fixedValue; value uniform 0; }\n\
               sides { type slip; }\n    \"sphere.*\" { type zeroGradient; }\n}\n"
}
