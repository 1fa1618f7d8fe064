/*---------------------------------------------------------------------------*\
cfddemFoam -- unresolved CFD-DEM: volume-averaged Navier-Stokes (PISO) for an incompressible
Newtonian fluid, coupled in one process with LIGGGHTS (granular spheres, Hertz-Mindlin).

VANS form solved ("model A" / set II of Zhou et al., J. Fluid Mech. 661 (2010) 482; kinematic,
p the resolved dynamic pressure divided by rho_f; hydrostatics and the imposed mean gradient G
split off: p_total = rho_f (p + g.x) + G.x):
    d(eps)/dt + div(eps U) = 0
    d(eps U)/dt + div(eps U U) - div(eps nu (grad U + dev2 grad U^T))
        = - eps grad p - eps G/rho_f - (Ksl/rho_f)(U - Us)
    Ksl = sum_p w_pc beta_p / V_c,  Us = sum_p w_pc beta_p v_p / sum_p w_pc beta_p
Each particle feels (beside contacts)
    F_p = beta_p (u_f@p - v_p)  -  V_p (rho_f grad p@p + G)  +  (rho_p - rho_f) V_p g,
the last term as LIGGGHTS gravity of magnitude |g| (1 - rho_f/rho_p) (the case-file convention:
gravity acts on the particles' excess mass; the fluid's weight is balanced hydrostatically).
The drag is semi-implicit in the fluid (fvm::Sp), explicit and held over the DEM sub-steps for
the particles, with the same beta and weights on both sides (see particleCoupling.H).

Void fraction: particle volumes distributed over the overlapped cells by quadrature points,
then smoothed by an implicit diffusion  eps - l^2 lap(eps) = eps_raw  (l = smoothing length / 2,
zero-gradient at walls; conservative), clipped to [epsMin, 1].

Per coupling step (CFD dt = couplingInterval * DEM dt):
  1. DEM: couplingInterval LIGGGHTS steps with the forces of the last step
  2. gather particles by id; void fraction eps^{n+1}; beta_p from U^n, eps^{n+1} at x^{n+1}
  3. PISO step n -> n+1 with implicit drag
  4. particle forces from U^{n+1}, grad p^{n+1} with the beta of step 2 -> LIGGGHTS
\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pisoControl.H"
#include "OFstream.H"
#include "demLink.H"
#include "dragLaws.H"
#include "particleCoupling.H"

#include <chrono>
#include <memory>

using namespace cfddem;

namespace
{
double wallclock()
{
    return std::chrono::duration<double>
        (std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct EventState
{
    scalar time;
    vector gravity;        // m/s^2
    vector meanGradient;   // Pa/m (grad p_mean)
    scalar nu;             // m^2/s
    scalar rhoParticle;    // kg/m^3
};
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

    // ---- settings ------------------------------------------------------------------------------
    IOdictionary props
    (
        IOobject("cfddemProperties", runTime.constant(), mesh,
                 IOobject::MUST_READ, IOobject::NO_WRITE)
    );
    const scalar rhoF = readScalar(props.lookup("rhoFluid"));
    const label couplingInterval = readLabel(props.lookup("couplingInterval"));
    const scalar demDtExpected = readScalar(props.lookup("demTimeStep"));
    const DragLaw dragLaw = dragLawFromName(word(props.lookup("drag")));
    const scalar smoothingLength = readScalar(props.lookup("smoothingLength"));
    const scalar epsMin = readScalar(props.lookup("voidFractionMin"));
    const label quadK = readLabel(props.lookup("quadratureLattice"));
    const vector boxLo(props.lookup("boxMin"));
    const vector boxHi(props.lookup("boxMax"));
    const Vector<label> nCells(props.lookup("nCells"));
    const Vector<label> periodicL(props.lookup("periodic"));
    const Vector<bool> periodic(periodicL.x() != 0, periodicL.y() != 0, periodicL.z() != 0);
    const label flowAxis = readLabel(props.lookup("flowAxis"));
    const scalar outputInterval = readScalar(props.lookup("outputInterval"));
    const fileName demInput(props.lookup("demInput"));
    const fileName outDir(props.lookup("seriesDir"));

    label inflowPatch = -1;
    vector inflowVelocity(Zero);
    if (props.found("inflowPatch"))
    {
        inflowPatch = mesh.boundaryMesh().findPatchID(word(props.lookup("inflowPatch")));
        inflowVelocity = vector(props.lookup("inflowSuperficialVelocity"));
        if (inflowPatch < 0)
        {
            FatalErrorInFunction << "inflowPatch not found" << exit(FatalError);
        }
    }

    std::vector<EventState> events;
    {
        const dictionary& evDict = props.subDict("events");   // e0, e1, ... in time order
        for (label i = 0; evDict.found("e" + Foam::name(i)); ++i)
        {
            const dictionary& d = evDict.subDict("e" + Foam::name(i));
            EventState e;
            e.time = readScalar(d.lookup("time"));
            e.gravity = vector(d.lookup("gravity"));
            e.meanGradient = vector(d.lookup("meanPressureGradient"));
            e.nu = readScalar(d.lookup("nu"));
            e.rhoParticle = readScalar(d.lookup("rhoParticle"));
            events.push_back(e);
        }
        if (events.empty() || events[0].time > 0)
        {
            FatalErrorInFunction << "events must start with the state at time 0" << exit(FatalError);
        }
    }
    size_t nextEvent = 0;

    // ---- fields ----------------------------------------------------------------------------------
    Info<< "Reading field p" << endl;
    volScalarField p
    (
        IOobject("p", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
        mesh
    );
    Info<< "Reading field U" << endl;
    volVectorField U
    (
        IOobject("U", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
        mesh
    );
    volScalarField voidfraction
    (
        IOobject("voidfraction", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
        mesh
    );
    volScalarField epsRaw("voidfractionRaw", voidfraction);
    volScalarField Ksl
    (
        IOobject("Ksl", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh, dimensionedScalar("0", dimensionSet(1, -3, -1, 0, 0), 0.0)
    );
    volVectorField Us
    (
        IOobject("Us", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh, dimensionedVector("0", dimVelocity, Zero)
    );
    surfaceScalarField phi
    (
        IOobject("phi", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
        fvc::flux(voidfraction*U)
    );
    label pRefCell = 0;
    scalar pRefValue = 0.0;
    setRefCell(p, piso.dict(), pRefCell, pRefValue);
    mesh.setFluxRequired(p.name());

    dimensionedScalar nu("nu", dimViscosity, events[0].nu);
    dimensionedVector Gk("Gk", dimAcceleration, events[0].meanGradient/rhoF);   // G/rho_f
    const dimensionedScalar rhoFd("rhoF", dimDensity, rhoF);
    const dimensionedScalar smoothD("smoothD", dimArea, sqr(0.5*smoothingLength));

    // ---- DEM --------------------------------------------------------------------------------------
    std::unique_ptr<DemLink> dem
    (
        new DemLink(demInput, MPI_COMM_WORLD, (runTime.path()/"log.liggghts"))
    );
    const int nP = dem->nGlobal();
    const scalar dtCfd = runTime.deltaTValue();
    if (mag(dem->timestep()*couplingInterval - dtCfd) > 1e-9*dtCfd
     || mag(dem->timestep() - demDtExpected) > 1e-9*demDtExpected)
    {
        FatalErrorInFunction << "coupling rule broken: DEM dt " << dem->timestep() << " x "
            << couplingInterval << " != CFD dt " << dtCfd << exit(FatalError);
    }
    Info<< "LIGGGHTS: " << nP << " particles, DEM dt " << dem->timestep()
        << " s, coupling every " << couplingInterval << " DEM steps" << nl << endl;

    const CartesianLookup lookup(mesh, boxLo, boxHi, nCells, periodic);
    const std::vector<vector> quad = sphereQuadrature(quadK);
    const label M = quad.size();

    ParticleState P;
    // footprint of each particle: M quadrature points x 8 cloud-in-cell cells, with weights
    const label F = 8*M;
    std::vector<label> qCell(size_t(nP)*F, -1);   // local cell, -1 if elsewhere
    std::vector<double> qWeight(size_t(nP)*F, 0.0); // normalised: sum over all ranks = 1
    std::vector<double> betaP(nP, 0.0);
    std::vector<double> force(3*size_t(nP), 0.0);
    std::vector<double> dragForce(3*size_t(nP), 0.0);
    std::vector<double> fluidAtParticle(3*size_t(nP), 0.0), epsAtParticle(nP, 1.0);

    auto allreduce = [](std::vector<double>& a)
    {
        if (Pstream::parRun())
            MPI_Allreduce(MPI_IN_PLACE, a.data(), int(a.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    };

    // locate quadrature points, void fraction (raw + smoothed)
    auto computeVoidFraction = [&]()
    {
        std::vector<double> total(nP, 0.0);
        for (label ip = 0; ip < nP; ++ip)
        {
            const vector xc(P.x[3*ip], P.x[3*ip + 1], P.x[3*ip + 2]);
            for (label q = 0; q < M; ++q)
            {
                label* cells = &qCell[size_t(ip)*F + 8*q];
                scalar* w = &qWeight[size_t(ip)*F + 8*q];
                if (!lookup.cic(xc + P.radius[ip]*quad[q], cells, w))
                {
                    for (label k = 0; k < 8; ++k) { cells[k] = -1; w[k] = 0; }
                }
                for (label k = 0; k < 8; ++k)
                {
                    if (cells[k] >= 0) total[ip] += w[k];
                }
            }
        }
        allreduce(total);
        scalarField solid(mesh.nCells(), 0.0);
        for (label ip = 0; ip < nP; ++ip)
        {
            if (total[ip] <= 0)
            {
                FatalErrorInFunction << "particle id " << ip + 1 << " is outside the fluid mesh"
                    << exit(FatalError);
            }
            const scalar Vp = 4.0/3.0*M_PI*pow3(P.radius[ip]);
            for (label k = 0; k < F; ++k)
            {
                const size_t j = size_t(ip)*F + k;
                qWeight[j] /= total[ip];
                if (qCell[j] >= 0) solid[qCell[j]] += qWeight[j]*Vp;
            }
        }
        epsRaw.primitiveFieldRef() = 1.0 - solid/mesh.V().field();
        epsRaw.correctBoundaryConditions();
        fvScalarMatrix smoothEqn(fvm::Sp(dimensionedScalar("one", dimless, 1.0), voidfraction)
                                 - fvm::laplacian(smoothD, voidfraction) == epsRaw);
        smoothEqn.solve(mesh.solver("voidfraction"));
        voidfraction.primitiveFieldRef() = max(min(voidfraction.primitiveField(), 1.0), epsMin);
        voidfraction.correctBoundaryConditions();
        // fixed superficial inflow (verification cases): interstitial velocity = U_s / eps there
        if (inflowPatch >= 0)
        {
            fvPatchVectorField& Ub = U.boundaryFieldRef()[inflowPatch];
            const scalarField& epsB = voidfraction.boundaryField()[inflowPatch];
            Ub == vectorField(epsB.size(), inflowVelocity)/epsB;
        }
    };

    // grad p for the particle force.  In a cell beside a zero-gradient pressure boundary (walls,
    // inlet) the Gauss gradient sees p_face = p_cell and halves the normal component; a bed resting
    // there would lose half its pressure support.  There the normal component is replaced by the
    // one-sided difference with the next interior cell (kept as is if that cell is on another rank).
    auto pressureGradient = [&]()
    {
        tmp<volVectorField> tg(fvc::grad(p));
        volVectorField& g = tg.ref();
        forAll(mesh.boundary(), patchi)
        {
            const fvPatch& pp = mesh.boundary()[patchi];
            if (pp.coupled() || p.boundaryField()[patchi].fixesValue()) continue;
            const labelUList& fc = pp.faceCells();
            const vectorField nf(pp.nf());
            forAll(fc, f)
            {
                const label c = fc[f];
                direction a = 0;
                for (direction k = 1; k < 3; ++k) if (mag(nf[f][k]) > mag(nf[f][a])) a = k;
                const scalar h = (boxHi[a] - boxLo[a])/nCells[a];
                const scalar sgn = nf[f][a] > 0 ? 1.0 : -1.0;
                vector xin = mesh.C()[c];
                xin[a] -= sgn*h;
                const label c2 = lookup.cell(xin);
                if (c2 >= 0 && c2 != c) g[c][a] = sgn*(p[c] - p[c2])/h;
            }
        }
        return tg;
    };

    // interpolate cell fields to each particle with the quadrature weights
    auto interpolate = [&](std::vector<double>& uP, std::vector<double>& gradpP,
                           std::vector<double>& epsP, const volVectorField& gradp)
    {
        uP.assign(3*nP, 0.0); gradpP.assign(3*nP, 0.0); epsP.assign(nP, 0.0);
        for (label ip = 0; ip < nP; ++ip)
        {
            for (label q = 0; q < F; ++q)
            {
                const label c = qCell[size_t(ip)*F + q];
                if (c < 0) continue;
                const scalar w = qWeight[size_t(ip)*F + q];
                for (direction k = 0; k < 3; ++k)
                {
                    uP[3*ip + k] += w*U[c][k];
                    gradpP[3*ip + k] += w*gradp[c][k];
                }
                epsP[ip] += w*voidfraction[c];
            }
        }
        allreduce(uP); allreduce(gradpP); allreduce(epsP);
    };

    // drag coefficients from the current fluid state -> Ksl, Us
    auto computeDrag = [&]()
    {
        std::vector<double> uP, gradpP, epsP;
        interpolate(uP, gradpP, epsP, pressureGradient());
        const scalar mu = nu.value()*rhoF;
        scalarField kSum(mesh.nCells(), 0.0);
        vectorField kvSum(mesh.nCells(), Zero);
        for (label ip = 0; ip < nP; ++ip)
        {
            vector slip(uP[3*ip] - P.v[3*ip], uP[3*ip + 1] - P.v[3*ip + 1], uP[3*ip + 2] - P.v[3*ip + 2]);
            betaP[ip] = beta(dragLaw, 2*P.radius[ip], epsP[ip], mag(slip), rhoF, mu);
            const vector vp(P.v[3*ip], P.v[3*ip + 1], P.v[3*ip + 2]);
            for (label q = 0; q < F; ++q)
            {
                const label c = qCell[size_t(ip)*F + q];
                if (c < 0) continue;
                const scalar w = qWeight[size_t(ip)*F + q];
                kSum[c] += w*betaP[ip];
                kvSum[c] += w*betaP[ip]*vp;
            }
        }
        Ksl.primitiveFieldRef() = kSum/mesh.V().field();
        Us.primitiveFieldRef() = kvSum/max(kSum, VSMALL);
        Ksl.correctBoundaryConditions();
        Us.correctBoundaryConditions();
    };

    // particle forces from the new fluid state, same beta and weights: drag + pressure gradient
    auto computeParticleForces = [&]()
    {
        std::vector<double> uP, gradpP, epsP;
        interpolate(uP, gradpP, epsP, pressureGradient());
        fluidAtParticle = uP;
        epsAtParticle = epsP;
        const vector G = Gk.value()*rhoF;
        for (label ip = 0; ip < nP; ++ip)
        {
            const scalar Vp = 4.0/3.0*M_PI*pow3(P.radius[ip]);
            for (direction k = 0; k < 3; ++k)
            {
                const scalar fd = betaP[ip]*(uP[3*ip + k] - P.v[3*ip + k]);
                dragForce[3*ip + k] = fd;
                force[3*ip + k] = fd - Vp*(rhoF*gradpP[3*ip + k] + G[k]);
            }
        }
    };

    auto applyEvents = [&](scalar t)
    {
        while (nextEvent < events.size() && events[nextEvent].time <= t + 1e-12*dtCfd)
        {
            const EventState& e = events[nextEvent];
            nu.value() = e.nu;
            Gk.value() = e.meanGradient/rhoF;
            const scalar gMag = mag(e.gravity)*(1.0 - rhoF/e.rhoParticle);
            dem->command("unfix cfddem_gravity");
            {
                std::ostringstream s;
                s.precision(17);
                s << "set group all density " << e.rhoParticle;
                if (nP > 0) dem->command(s.str());   // 'set' refuses an empty system
                std::ostringstream g;
                g.precision(17);
                vector dir = mag(e.gravity) > 0 ? e.gravity/mag(e.gravity) : vector(0, 0, -1);
                g << "fix cfddem_gravity all gravity " << std::fabs(gMag) << " vector "
                  << (gMag >= 0 ? 1 : -1)*dir.x() << " " << (gMag >= 0 ? 1 : -1)*dir.y() << " "
                  << (gMag >= 0 ? 1 : -1)*dir.z();
                dem->command(g.str());
            }
            Info<< "event at t = " << e.time << " s: g = " << e.gravity << " m/s^2, G = "
                << e.meanGradient << " Pa/m, nu = " << e.nu << " m^2/s, rho_p = "
                << e.rhoParticle << " kg/m^3" << endl;
            ++nextEvent;
        }
    };

    // ---- output ---------------------------------------------------------------------------------
    autoPtr<OFstream> particleOut, fluidOut;
    if (Pstream::master())
    {
        mkDir(outDir);
        particleOut.reset(new OFstream(outDir/"particles.csv"));
        particleOut().precision(12);
        particleOut() << "t_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,density,ufx,ufy,ufz,eps,fx,fy,fz" << nl;
        fluidOut.reset(new OFstream(outDir/"fluid.csv"));
        fluidOut().precision(17);
        fluidOut() << "t_s,dt_s,flux_m3_s,max_div_1_s,eps_min,eps_max,"
                      "drag_sum_x,drag_sum_y,drag_sum_z,source_sum_x,source_sum_y,source_sum_z,"
                      "pforce_sum_x,pforce_sum_y,pforce_sum_z";
        forAll(mesh.boundary(), patchi)
        {
            if (!mesh.boundary()[patchi].coupled())
                fluidOut() << ",p_mean_Pa_" << mesh.boundary()[patchi].name();
        }
        forAll(mesh.boundary(), patchi)
        {
            if (!mesh.boundary()[patchi].coupled())
                fluidOut() << ",p_integral_Pa_s_" << mesh.boundary()[patchi].name();
        }
        fluidOut() << nl;
    }
    scalar maxDiv = 0.0;
    // patch-mean pressures (Pa) and their time integrals over every step (Pa s): time averages
    // of a pressure that fluctuates from step to step need every step, not the output samples
    auto patchPressures = [&]()
    {
        // at zero-gradient patches p_face is extrapolated linearly from the two cells inside
        // (p_face = p_c + (p_c - p_c2)/2), not taken as the cell value half a cell away
        List<scalar> out;
        forAll(mesh.boundary(), patchi)
        {
            const fvPatch& pp = mesh.boundary()[patchi];
            if (pp.coupled()) continue;   // same list on every rank (sizes may be 0)
            scalarField pf(p.boundaryField()[patchi]);
            if (!p.boundaryField()[patchi].fixesValue())
            {
                const labelUList& fc = pp.faceCells();
                const vectorField nf(pp.nf());
                forAll(fc, f)
                {
                    direction a = 0;
                    for (direction k = 1; k < 3; ++k) if (mag(nf[f][k]) > mag(nf[f][a])) a = k;
                    vector xin = mesh.C()[fc[f]];
                    xin[a] -= (nf[f][a] > 0 ? 1.0 : -1.0)*(boxHi[a] - boxLo[a])/nCells[a];
                    const label c2 = lookup.cell(xin);
                    if (c2 >= 0 && c2 != fc[f]) pf[f] = p[fc[f]] + 0.5*(p[fc[f]] - p[c2]);
                }
            }
            out.append(rhoF*gSum(pf*pp.magSf())/gSum(pp.magSf()));
        }
        return out;
    };
    List<scalar> pIntegral(patchPressures().size(), 0.0);
    auto writeSeries = [&]()
    {
        const scalar t = runTime.value();
        if (Pstream::master())
        {
            for (label ip = 0; ip < nP; ++ip)
            {
                OFstream& o = particleOut();
                o << t << ',' << ip + 1;
                for (direction k = 0; k < 3; ++k) o << ',' << P.xUnwrapped[3*ip + k];
                for (direction k = 0; k < 3; ++k) o << ',' << P.v[3*ip + k];
                for (direction k = 0; k < 3; ++k) o << ',' << P.omega[3*ip + k];
                o << ',' << P.radius[ip] << ',' << P.density[ip];
                for (direction k = 0; k < 3; ++k) o << ',' << fluidAtParticle[3*ip + k];
                o << ',' << epsAtParticle[ip];
                for (direction k = 0; k < 3; ++k) o << ',' << force[3*ip + k];
                o << nl;
            }
        }
        const scalar L = boxHi[flowAxis] - boxLo[flowAxis];
        const scalar flux = gSum(voidfraction.primitiveField()*U.primitiveField().component(flowAxis)
                                 *mesh.V().field())/L;
        // exchange diagnostics: drag on particles vs fluid momentum source, same state
        vector dragSum(Zero), pforceSum(Zero);
        for (label ip = 0; ip < nP; ++ip)
        {
            dragSum += vector(dragForce[3*ip], dragForce[3*ip + 1], dragForce[3*ip + 2]);
            pforceSum += vector(force[3*ip], force[3*ip + 1], force[3*ip + 2])
                       - vector(dragForce[3*ip], dragForce[3*ip + 1], dragForce[3*ip + 2]);
        }
        const vector sourceSum = gSum(Ksl.primitiveField()*(Us.primitiveField() - U.primitiveField())
                                      *mesh.V().field());
        const List<scalar> pMeans(patchPressures());
        const scalar epsLo = gMin(voidfraction.primitiveField());   // collectives: all ranks
        const scalar epsHi = gMax(voidfraction.primitiveField());
        if (Pstream::master())
        {
            OFstream& o = fluidOut();
            o << t << ',' << runTime.deltaTValue() << ',' << flux << ',' << maxDiv << ','
              << epsLo << ',' << epsHi;
            for (direction k = 0; k < 3; ++k) o << ',' << dragSum[k];
            for (direction k = 0; k < 3; ++k) o << ',' << sourceSum[k];
            for (direction k = 0; k < 3; ++k) o << ',' << pforceSum[k];
            forAll(pMeans, i) o << ',' << pMeans[i];
            forAll(pIntegral, i) o << ',' << pIntegral[i];
            o << nl;
            o.flush();
            particleOut().flush();
        }
    };

    // ---- initial state --------------------------------------------------------------------------
    double tDem = 0, tCfd = 0, tCouple = 0;
    const double tStart = wallclock();
    applyEvents(runTime.value());
    dem->gather(P);
    computeVoidFraction();
    voidfraction.oldTime();                       // keep eps^n for d(eps)/dt
    phi = fvc::flux(voidfraction*U);
    computeDrag();
    computeParticleForces();
    dem->setCouplingForce(force);
    writeSeries();
    const label outputEvery = max(label(1), label(std::round(outputInterval/dtCfd)));
    tCouple += wallclock() - tStart;

    const scalar endTime = runTime.endTime().value();
    const label nSteps = label(std::round((endTime - runTime.value())/dtCfd));
    label step = 0;
    double lastPrint = wallclock();
    Info<< "Starting time loop: " << nSteps << " steps of " << dtCfd << " s" << nl << endl;

    while (runTime.run())
    {
        applyEvents(runTime.value());
        ++runTime;
        ++step;

        // 1. DEM over one CFD step
        double t0 = wallclock();
        dem->run(couplingInterval);
        double t1 = wallclock();
        tDem += t1 - t0;

        // 2. particles -> void fraction, drag coefficients
        dem->gather(P);
        computeVoidFraction();
        computeDrag();
        double t2 = wallclock();
        tCouple += t2 - t1;

        // 3. fluid: PISO
        fvVectorMatrix UEqn
        (
            fvm::ddt(voidfraction, U)
          + fvm::div(phi, U)
          - fvm::laplacian(nu*voidfraction, U)
          - fvc::div(nu*voidfraction*dev2(T(fvc::grad(U))))
         ==
            Ksl/rhoFd*Us - fvm::Sp(Ksl/rhoFd, U) - voidfraction*Gk
        );
        if (piso.momentumPredictor())
        {
            solve(UEqn == -voidfraction*fvc::grad(p));
        }
        while (piso.correct())
        {
            volScalarField rAU(1.0/UEqn.A());
            surfaceScalarField eps2rAUf("(eps2rAU)", fvc::interpolate(sqr(voidfraction)*rAU));
            volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p));
            surfaceScalarField phiHbyA
            (
                "phiHbyA",
                fvc::flux(voidfraction*HbyA)
              + fvc::interpolate(voidfraction*rAU)*fvc::ddtCorr(voidfraction, U, phi)
            );
            while (piso.correctNonOrthogonal())
            {
                fvScalarMatrix pEqn
                (
                    fvm::laplacian(eps2rAUf, p) == fvc::div(phiHbyA) + fvc::ddt(voidfraction)
                );
                pEqn.setReference(pRefCell, pRefValue);
                pEqn.solve(mesh.solver(p.select(piso.finalInnerIter())));
                if (piso.finalNonOrthogonalIter())
                {
                    phi = phiHbyA - pEqn.flux();
                }
            }
            U = HbyA - rAU*voidfraction*fvc::grad(p);
            U.correctBoundaryConditions();
        }
        maxDiv = gMax(mag(fvc::div(phi) + fvc::ddt(voidfraction))().primitiveField());
        {
            const List<scalar> pNow(patchPressures());
            forAll(pIntegral, i) pIntegral[i] += pNow[i]*dtCfd;
        }
        double t3 = wallclock();
        tCfd += t3 - t2;

        // 4. forces for the next DEM interval
        computeParticleForces();
        dem->setCouplingForce(force);
        tCouple += wallclock() - t3;

        runTime.write();
        if (step % outputEvery == 0) writeSeries();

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
