/*---------------------------------------------------------------------------*\
cfddemFoam -- unresolved CFD-DEM: volume-averaged Navier-Stokes (PISO) for an incompressible
Newtonian fluid, coupled in one process with LIGGGHTS (granular spheres, Hertz-Mindlin).

VANS form solved ("model A" / set II of Zhou et al., J. Fluid Mech. 661 (2010) 482; kinematic,
p the resolved dynamic pressure divided by rho_f; hydrostatics and the imposed mean gradient G
split off: p_total = rho_f (p + g.x) + G.x):
    d(eps)/dt + div(eps U) = 0                                            (pEqn.H)
    d(eps U)/dt + div(eps U U) - div(eps nu (grad U + dev2 grad U^T))
        = - eps grad p - eps G/rho_f - (Ksl/rho_f)(U - Us)                (UEqn.H)
    Ksl = sum_p w_pc beta_p / V_c,  Us = sum_p w_pc beta_p v_p / sum_p w_pc beta_p
Each particle feels (beside contacts)
    F_p = beta_p (u_f@p - v_p)  -  V_p (rho_f grad p@p + G)  +  (rho_p - rho_f) V_p g,
the last term as LIGGGHTS gravity of magnitude |g| (1 - rho_f/rho_p) (the case-file convention:
gravity acts on the particles' excess mass; the fluid's weight is balanced hydrostatically).
The drag is semi-implicit in the fluid (fvm::Sp), explicit and held over the DEM sub-steps for
the particles, with the same beta and weights on both sides (ParticleCoupling.H).

Per coupling step (CFD dt = couplingInterval * DEM dt):
  1. DEM: couplingInterval LIGGGHTS steps with the forces of the last step
  2. gather particles by id; void fraction eps^{n+1} (voidFractionEqn.H); beta_p from U^n,
     eps^{n+1} at x^{n+1}
  3. PISO step n -> n+1 with implicit drag (UEqn.H, pEqn.H)
  4. particle forces from U^{n+1}, grad p^{n+1} with the beta of step 2 -> LIGGGHTS
\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pisoControl.H"
#include "demLink.H"
#include "dragLaws.H"
#include "cartesianLookup.H"
#include "kernelSmoother.H"
#include "ParticleCoupling.H"
#include "forcingEvents.H"
#include "seriesOutput.H"
#include "wallLayer.H"

#include <chrono>
#include <memory>

using namespace cfddem;

static double wallclock()
{
    return std::chrono::duration<double>
        (std::chrono::steady_clock::now().time_since_epoch()).count();
}

int main(int argc, char *argv[])
{
    argList::addNote("CFD-DEM: VANS (PISO) + LIGGGHTS in one process (slugflow cfddem)");
    #include "setRootCase.H"

    int mpiUp = 0;
    MPI_Initialized(&mpiUp);
    const bool ownMpi = !mpiUp;
    if (ownMpi) MPI_Init(&argc, &argv);   // serial run: OpenFOAM did not start MPI

    #include "createTime.H"
    #include "createMesh.H"
    pisoControl piso(mesh);
    #include "readCouplingProperties.H"
    #include "createFields.H"
    #include "createCoupling.H"
    SeriesOutput series(mesh, lattice, outDir, rhoF, boxHi[flowAxis] - boxLo[flowAxis], flowAxis, p);
    scalar maxDiv = 0.0;

    // ---- initial state --------------------------------------------------------------------------
    double tDem = 0, tCfd = 0, tCouple = 0;
    const double tStart = wallclock();
    events.apply(runTime.value(), dtCfd, rhoF, nP, nu, Gk, *dem);
    dem->gather(P);
    #include "voidFractionEqn.H"
    voidfraction.oldTime();                       // keep eps^n for d(eps)/dt
    phi = fvc::flux(voidfraction*U);
    coupling.drag(P, U, voidfraction, nu.value(), Ksl, Us);
    coupling.forces(P, U, voidfraction, p, Gk.value()*rhoF);
    coupling.checkExchange(Ksl, Us, U);
    dem->setCouplingForce(coupling.force());
    series.write(runTime.value(), dtCfd, maxDiv, P, coupling, U, voidfraction, p, Ksl, Us);
    const label outputEvery = max(label(1), label(std::round(outputInterval/dtCfd)));
    tCouple += wallclock() - tStart;

    const scalar endTime = runTime.endTime().value();
    const label nSteps = label(std::round((endTime - runTime.value())/dtCfd));
    label step = 0;
    double lastPrint = wallclock();
    Info<< "Starting time loop: " << nSteps << " steps of " << dtCfd << " s" << nl << endl;

    while (runTime.run())
    {
        events.apply(runTime.value(), dtCfd, rhoF, nP, nu, Gk, *dem);
        ++runTime;
        ++step;

        // 1. DEM over one CFD step
        double t0 = wallclock();
        dem->run(couplingInterval);
        double t1 = wallclock();
        tDem += t1 - t0;

        // 2. particles -> void fraction, drag coefficients
        dem->gather(P);
        #include "voidFractionEqn.H"
        coupling.drag(P, U, voidfraction, nu.value(), Ksl, Us);
        double t2 = wallclock();
        tCouple += t2 - t1;

        // 3. fluid: PISO
        #include "UEqn.H"
        while (piso.correct())
        {
            #include "pEqn.H"
        }
        maxDiv = gMax(mag(fvc::div(phi) + fvc::ddt(voidfraction))().primitiveField());
        series.accumulate(p, dtCfd);
        double t3 = wallclock();
        tCfd += t3 - t2;

        // 4. forces for the next DEM interval
        coupling.forces(P, U, voidfraction, p, Gk.value()*rhoF);
        coupling.checkExchange(Ksl, Us, U);
        dem->setCouplingForce(coupling.force());
        tCouple += wallclock() - t3;

        runTime.write();
        if (step % outputEvery == 0)
        {
            series.write(runTime.value(), dtCfd, maxDiv, P, coupling, U, voidfraction, p, Ksl, Us);
        }

        const double now = wallclock();
        if (now - lastPrint > 5.0 || step == nSteps)
        {
            const double msPerStep = 1e3*(now - tStart)/step;
            Info<< "t = " << runTime.timeName() << " s  dt = " << dtCfd << " s  "
                << msPerStep << " ms/step  ETA " << msPerStep*(nSteps - step)/1e3 << " s"
                << "  (CFD " << tCfd << " s, DEM " << tDem << " s, coupling " << tCouple << " s)"
                << endl;
            lastPrint = now;
        }
    }

    const double tTotal = wallclock() - tStart;
    const label nCellsTotal = returnReduce(mesh.nCells(), sumOp<label>());   // all ranks
    if (Pstream::master())
    {
        OFstream t(outDir/"timings.json");
        t << "{\"wall_s\": " << tTotal << ", \"cfd_s\": " << tCfd << ", \"dem_s\": " << tDem
          << ", \"coupling_s\": " << tCouple << ", \"steps\": " << step
          << ", \"dem_steps\": " << step*couplingInterval << ", \"particles\": " << nP
          << ", \"cells\": " << nCellsTotal
          << ", \"ranks\": " << Pstream::nProcs() << "}" << nl;
    }
    Info<< "End: wall " << tTotal << " s (CFD " << tCfd << ", DEM " << tDem << ", coupling "
        << tCouple << ")" << endl;

    dem.reset();
    if (ownMpi) MPI_Finalize();
    return 0;
}
