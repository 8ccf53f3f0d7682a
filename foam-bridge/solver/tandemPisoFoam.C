// SPDX-License-Identifier: GPL-3.0-or-later
/*---------------------------------------------------------------------------*\
Application
    tandemPisoFoam

Description
    Transient PISO solver for the volume-averaged incompressible equations of unresolved CFD-DEM
    (the fluid side of tandem), after CFDEMcoupling's cfdemSolverPiso, written for the OpenFOAM
    v1912 API:

        d(eps)/dt + div(eps U) = 0
        d(eps U)/dt + div(phi U) - div(eps tau)
            = -eps grad p (model A) | -grad p (model B) - Ksl/rho (U - Us) + f/rho

    with phi the eps-weighted face flux, p kinematic, tau the viscous + turbulent stress of the
    case's turbulence model. With eps = 1, Ksl = 0, f = 0 it is pisoFoam, bit for bit.

    Standalone it runs its own time loop like pisoFoam. With TANDEM_SHM and TANDEM_CHANNEL_FD in
    the environment it is a peer of the tandem coupler and advances one step per STEP message
    (tandemChannel.H).

    Derived from OpenFOAM's pisoFoam (Copyright (C) 2011-2017 OpenFOAM Foundation, GPL-3.0-or-later).
\*---------------------------------------------------------------------------*/

// System and channel headers before OpenFOAM's.
#include "tandemChannel.H"

#include "fvCFD.H"
#include "singlePhaseTransportModel.H"
#include "turbulentTransportModel.H"
#include "pisoControl.H"
#include "fvOptions.H"

#include "channelFields.H"
#include "stressTerms.H"
#include "voidfractionTerms.H"

#include <sstream>

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

//- Reports a failure (stderr, and the coupler in channel mode) and exits non-zero. std::exit, not
//  return: returning would destroy argList, whose destructor exits with status 0.
[[noreturn]] static void failed(tandem::FluidChannel& channel, const std::string& text)
{
    Foam::Info<< Foam::endl;
    std::fprintf(stderr, "tandemPisoFoam: FatalError: %s\n", text.c_str());
    channel.fail(text);
    std::exit(1);
}

int main(int argc, char *argv[])
{
    // Attach before anything can fail, so every later failure can be reported to the coupler.
    tandem::FluidChannel channel;
    if (tandem::FluidChannel::requested())
    {
        channel.attach();
    }

    argList::addNote
    (
        "Transient PISO solver for the volume-averaged incompressible equations"
        " (CFD-DEM fluid side of tandem)."
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"

    // The handler must run while `args` is alive: ~argList() ends the process itself (with status
    // 0, through fileOperation/UPstream), so an exception unwinding past it would never be caught.
    if (channel.active())
    {
        // Errors become exceptions so they reach the coupler as ERROR + text instead of an exit.
        // (Argument errors above still exit with OpenFOAM's own message on stderr.)
        FatalError.throwExceptions();
        FatalIOError.throwExceptions();
    }

    try
    {
    #include "createTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "createFields.H"
    #include "createCouplingFields.H"
    #include "createCoupling.H"
    #include "initContinuityErrs.H"

    turbulence->validate();

    if (channel.active())
    {
        tandem::Header& hdr = channel.header();
        if (hdr.capacity < static_cast<std::uint64_t>(mesh.nCells()))
        {
            FatalErrorInFunction
                << "channel capacity " << label(hdr.capacity) << " rows < " << mesh.nCells()
                << " cells: does the coupler read the same mesh?" << exit(FatalError);
        }
        if (!(hdr.rho > 0))
        {
            FatalErrorInFunction
                << "channel header rho = " << hdr.rho << " (must be > 0)" << exit(FatalError);
        }
        rho.value() = hdr.rho;
        coupling.modelA = (hdr.flags & tandem::FLAG_MODEL_A) != 0;
        coupling.ddtFromParticleFlux = (hdr.flags & tandem::FLAG_DDT_VOIDFRACTION_PARTICLE_FLUX) != 0;
        coupling.ddtVoidfraction =
            (hdr.flags & tandem::FLAG_DDT_VOIDFRACTION) != 0 || coupling.ddtFromParticleFlux;
        coupling.solveFlow = (hdr.flags & tandem::FLAG_NO_FLOW_SOLVE) == 0;
        coupling.resumed = (hdr.flags & tandem::FLAG_RESUMED) != 0;
        coupling.dynamicVoidfraction = channel.f64(tandem::VOIDFRACTION, 1) != nullptr;
        coupling.implicitDrag = coupling.implicitDrag || channel.f64(tandem::KSL, 1) != nullptr;
        coupling.explicitForce =
            coupling.explicitForce || channel.f64(tandem::F_EXPLICIT, 3) != nullptr;
        if (channel.f64(tandem::US, 3)) Us.writeOpt() = IOobject::AUTO_WRITE;
        if (coupling.implicitDrag) Ksl.writeOpt() = IOobject::AUTO_WRITE;
        if (coupling.explicitForce) fExplicit.writeOpt() = IOobject::AUTO_WRITE;
    }

    Info<< "Coupling: model " << (coupling.modelA ? "A (-eps grad p)" : "B (-grad p)")
        << ", ddt(voidfraction) "
        << (!coupling.ddtVoidfraction ? "off" : coupling.ddtFromParticleFlux ? "div(Us (1 - eps))" : "on")
        << (coupling.solveFlow ? "" : ", flow not solved (solveFlow off)")
        << (coupling.resumed ? ", resumed" : "")
        << ", Ksl " << (coupling.implicitDrag ? "on" : "off")
        << ", fExplicit " << (coupling.explicitForce ? "on" : "off")
        << ", rho " << rho.value()
        << (channel.active() ? ", channel " : ", standalone")
        << (channel.active() ? channel.name().c_str() : "")
        << nl << endl;

    // Inputs arrive after ++runTime, so the previous values are already the old-time ones.
    auto readInputs = [&]()
    {
        const double t0 = tandem::nowSeconds();
        if (double* a = channel.f64(tandem::VOIDFRACTION, 1)) tandemIO::fromArray(voidfraction, a);
        if (double* a = channel.f64(tandem::US, 3)) tandemIO::fromArray(Us, a);
        if (double* a = channel.f64(tandem::KSL, 1)) tandemIO::fromArray(Ksl, a);
        if (double* a = channel.f64(tandem::F_EXPLICIT, 3)) tandemIO::fromArray(fExplicit, a);
        channel.header().peer_copy_seconds += tandem::nowSeconds() - t0;
    };

    // Outputs the coupler did not put in the segment are not computed. Computing grad p and
    // div tau is the fluid's own work (as in CFDEM's force models): only the copies are timed
    // as exchange (Header::peer_copy_seconds); the rest stays in the step's CFD time.
    auto writeOutputs = [&]()
    {
        tmp<volVectorField> gradP;
        tmp<volVectorField> divTauU;
        tmp<volScalarField> nuLaminar;
        if (channel.f64(tandem::GRAD_P_KINEMATIC, 3)) gradP = fvc::grad(p);
        if (channel.f64(tandem::DIV_TAU_KINEMATIC, 3))
        {
            divTauU = tandemPhysics::divTau(turbulence->nuEff(), U);
        }
        if (channel.f64(tandem::NU, 1)) nuLaminar = laminarTransport.nu();
        const double t0 = tandem::nowSeconds();
        tandem::Header& hdr = channel.header();
        if (double* a = channel.f64(tandem::U, 3)) tandemIO::toArray(U.primitiveField(), a);
        if (double* a = channel.f64(tandem::P_KINEMATIC, 1)) tandemIO::toArray(p.primitiveField(), a);
        if (double* a = channel.f64(tandem::GRAD_P_KINEMATIC, 3))
        {
            tandemIO::toArray(gradP().primitiveField(), a);
        }
        if (double* a = channel.f64(tandem::DIV_TAU_KINEMATIC, 3))
        {
            tandemIO::toArray(divTauU().primitiveField(), a);
        }
        if (double* a = channel.f64(tandem::NU, 1))
        {
            tandemIO::toArray(nuLaminar().primitiveField(), a);
        }
        hdr.time = runTime.value();
        hdr.count = static_cast<std::uint64_t>(mesh.nCells());
        hdr.peer_copy_seconds += tandem::nowSeconds() - t0;
    };

    if (channel.active())
    {
        channel.header().dt = runTime.deltaTValue();
        writeOutputs();
        channel.send(tandem::HELLO, static_cast<std::uint64_t>(mesh.nCells()));
    }

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

    Info<< "\nStarting time loop\n" << endl;

    // The start time is on disk already: a STOP before any STEP must not rewrite 0/.
    label lastWrittenIndex = runTime.timeIndex();
    bool firstStep = true;
    while (true)
    {
        if (channel.active())
        {
            const tandem::Message m = channel.receive();
            if (m.kind == tandem::STOP)
            {
                if (lastWrittenIndex != runTime.timeIndex())
                {
                    runTime.writeNow();
                }
                // Time::run() executes the function objects (probes, ...) of the previous step
                // at the start of the next one; the last step has no next one, so do it here,
                // then end them as run() would at endTime.
                if (!firstStep)
                {
                    runTime.functionObjects().execute();
                }
                runTime.functionObjects().end();
                channel.send(tandem::BYE, 0);
                break;
            }
            if (m.kind != tandem::STEP)
            {
                FatalErrorInFunction
                    << "unexpected channel message kind " << label(m.kind) << exit(FatalError);
            }
            if (!runTime.run())
            {
                FatalErrorInFunction
                    << "STEP requested at t = " << runTime.value()
                    << " but controlDict endTime is " << runTime.endTime().value()
                    << ": raise endTime in the case" << exit(FatalError);
            }
        }
        else if (!runTime.run())
        {
            break;
        }

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        if (channel.active())
        {
            readInputs();
            // A resumed run's start time holds the eps of its last step: that is the old eps.
            if (firstStep && coupling.dynamicVoidfraction && !coupling.resumed)
            {
                // The coupler's first eps is the initial state: there is no earlier particle
                // configuration, so d(eps)/dt over the first step is zero rather than a jump from
                // the placeholder eps = 1 (which in a closed domain has no solution at all).
                voidfraction.oldTime() == voidfraction;
                Ueps.oldTime() == U.oldTime()*voidfraction;
            }
            firstStep = false;
        }

        if (coupling.solveFlow)
        {
            #include "CourantNo.H"

            // Pressure-velocity PISO corrector
            {
                #include "UEqn.H"

                // --- PISO loop
                while (piso.correct())
                {
                    #include "pEqn.H"
                }
            }

            laminarTransport.correct();
            turbulence->correct();
        }
        else
        {
            Info<< "skipping flow solution (solveFlow off)" << endl;
        }

        // Old-time eps*U for the next step's ddt correction.
        Ueps == U*voidfraction;

        std::int32_t doneStatus = 0;
        if (runTime.write())
        {
            lastWrittenIndex = runTime.timeIndex();
            doneStatus |= tandem::DONE_WROTE_TIME;
        }

        if (channel.active())
        {
            writeOutputs();
            channel.send(tandem::DONE, static_cast<std::uint64_t>(mesh.nCells()), doneStatus);
        }

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
    }
    catch (const Foam::error& err)
    {
        // error::message() is the bare text; the location helps when reading a coupler log.
        std::ostringstream os;
        os << err.message() << " (in " << err.functionName() << ", "
           << err.sourceFileName() << ":" << err.sourceFileLineNumber() << ")";
        failed(channel, os.str());
    }
    catch (const std::exception& e)
    {
        failed(channel, e.what());
    }
}


// ************************************************************************* //
