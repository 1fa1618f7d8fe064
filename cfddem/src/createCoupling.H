// LIGGGHTS in this process, on the same communicator
std::unique_ptr<DemLink> dem
(
    new DemLink(demInput, MPI_COMM_WORLD, (runTime.path()/"log.liggghts"))
);
const int nP = dem->nGlobal();
const scalar dtCfd = runTime.deltaTValue();
// coupling rule: couplingInterval DEM steps make one CFD step
if (mag(dem->timestep()*couplingInterval - dtCfd) > 1e-9*dtCfd
 || mag(dem->timestep() - demDtExpected) > 1e-9*demDtExpected)
{
    FatalErrorInFunction << "coupling rule broken: DEM dt " << dem->timestep() << " x "
        << couplingInterval << " != CFD dt " << dtCfd << exit(FatalError);
}
Info<< "LIGGGHTS: " << nP << " particles, DEM dt " << dem->timestep()
    << " s, coupling every " << couplingInterval << " DEM steps" << nl << endl;

const CartesianLookup lattice(mesh, boxLo, boxHi, nCells, periodic);
const KernelSmoother kernel(voidfraction, smoothingLength, lattice.minSpacing());
ParticleCoupling coupling(mesh, lattice, kernel, voidfraction.boundaryField().types(), quadK, dragLaw,
                          rhoF, nP);
ParticleState P;
