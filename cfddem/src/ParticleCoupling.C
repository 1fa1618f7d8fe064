// ParticleCoupling.C -- see ParticleCoupling.H.
#include "ParticleCoupling.H"

#include <mpi.h>

namespace cfddem
{

namespace
{
void allreduce(std::vector<double>& a)
{
    if (Pstream::parRun())
        MPI_Allreduce(MPI_IN_PLACE, a.data(), int(a.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
}

scalar sphereVolume(scalar r)
{
    return 4.0/3.0*M_PI*pow3(r);
}

// |a - b| <= tol max(|a|, |b|, floor): a coupling rule that must hold to round-off
void assertBalance(const char* rule, scalar a, scalar b, scalar scale, scalar tol)
{
    if (mag(a - b) > tol*max(scale, VSMALL))
    {
        FatalErrorInFunction << "coupling rule broken: " << rule << ": " << a << " vs " << b
            << " (scale " << scale << ")" << exit(FatalError);
    }
}
}


ParticleCoupling::ParticleCoupling
(
    const fvMesh& mesh, const CartesianLookup& lattice, const KernelSmoother& kernel,
    const wordList& smoothingTypes, label quadratureLattice, DragLaw law, scalar rhoFluid,
    label nParticles
)
:
    mesh_(mesh),
    lattice_(lattice),
    kernel_(kernel),
    kRaw_(IOobject("KslRaw", mesh.time().timeName(), mesh), mesh,
          dimensionedScalar("0", dimensionSet(1, -3, -1, 0, 0), 0.0), smoothingTypes),
    kvRaw_(IOobject("KslUsRaw", mesh.time().timeName(), mesh), mesh,
           dimensionedVector("0", dimensionSet(1, -2, -2, 0, 0), Zero), smoothingTypes),
    kv_(IOobject("KslUs", mesh.time().timeName(), mesh), mesh,
        dimensionedVector("0", dimensionSet(1, -2, -2, 0, 0), Zero), smoothingTypes),
    Uk_(IOobject("Ukernel", mesh.time().timeName(), mesh), mesh,
        dimensionedVector("0", dimVelocity, Zero), smoothingTypes),
    UkCurrent_(false),
    quad_(sphereQuadrature(quadratureLattice)),
    M_(quad_.size()),
    F_(8*M_),
    law_(law),
    rhoF_(rhoFluid),
    nP_(nParticles),
    qCell_(size_t(nP_)*F_, -1),
    qWeight_(size_t(nP_)*F_, 0.0),
    beta_(nP_, 0.0),
    force_(3*size_t(nP_), 0.0),
    dragForce_(3*size_t(nP_), 0.0),
    fluidAtParticle_(3*size_t(nP_), 0.0),
    epsAtParticle_(nP_, 1.0)
{}


void ParticleCoupling::smoothFluidVelocity(const volVectorField& U)
{
    if (UkCurrent_) return;
    kernel_.smooth(Uk_, U);     // U's internal field is the source; Uk_'s last value the first guess
    UkCurrent_ = true;
}


void ParticleCoupling::voidFraction(const ParticleState& P, volScalarField& epsRaw)
{
    std::vector<double> total(nP_, 0.0);
    for (label ip = 0; ip < nP_; ++ip)
    {
        const vector xc(P.x[3*ip], P.x[3*ip + 1], P.x[3*ip + 2]);
        for (label q = 0; q < M_; ++q)
        {
            label* cells = &qCell_[size_t(ip)*F_ + 8*q];
            scalar* w = &qWeight_[size_t(ip)*F_ + 8*q];
            if (!lattice_.cic(xc + P.radius[ip]*quad_[q], cells, w))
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
    scalarField solid(mesh_.nCells(), 0.0);
    scalar solidVolume = 0.0;
    for (label ip = 0; ip < nP_; ++ip)
    {
        if (total[ip] <= 0)
        {
            FatalErrorInFunction << "particle id " << ip + 1 << " is outside the fluid mesh"
                << exit(FatalError);
        }
        const scalar Vp = sphereVolume(P.radius[ip]);
        solidVolume += Vp;
        for (label k = 0; k < F_; ++k)
        {
            const size_t j = size_t(ip)*F_ + k;
            qWeight_[j] /= total[ip];
            if (qCell_[j] >= 0) solid[qCell_[j]] += qWeight_[j]*Vp;
        }
    }
    assertBalance("deposited solid volume = particle volume", gSum(solid), solidVolume,
                  solidVolume, 1e-10);
    epsRaw.primitiveFieldRef() = 1.0 - solid/mesh_.V().field();
    epsRaw.correctBoundaryConditions();
}


void ParticleCoupling::interpolate
(
    const volVectorField& Uk, const volScalarField& eps, const volVectorField* gradp,
    std::vector<double>& uP, std::vector<double>& gradpP, std::vector<double>& epsP
) const
{
    uP.assign(3*nP_, 0.0); gradpP.assign(3*nP_, 0.0); epsP.assign(nP_, 0.0);
    for (label ip = 0; ip < nP_; ++ip)
    {
        for (label q = 0; q < F_; ++q)
        {
            const label c = qCell_[size_t(ip)*F_ + q];
            if (c < 0) continue;
            const scalar w = qWeight_[size_t(ip)*F_ + q];
            for (direction k = 0; k < 3; ++k)
            {
                uP[3*ip + k] += w*Uk[c][k];
                if (gradp) gradpP[3*ip + k] += w*(*gradp)[c][k];
            }
            epsP[ip] += w*eps[c];
        }
    }
    allreduce(uP); allreduce(gradpP); allreduce(epsP);
}


void ParticleCoupling::drag
(
    const ParticleState& P, const volVectorField& U, const volScalarField& eps, scalar nu,
    volScalarField& Ksl, volVectorField& Us
)
{
    smoothFluidVelocity(U);
    UkCurrent_ = false;                 // U changes in the fluid step that follows
    std::vector<double> uP, gradpP, epsP;
    interpolate(Uk_, eps, nullptr, uP, gradpP, epsP);
    const scalar mu = nu*rhoF_;
    scalarField kSum(mesh_.nCells(), 0.0);
    vectorField kvSum(mesh_.nCells(), Zero);
    scalar betaSum = 0.0;
    for (label ip = 0; ip < nP_; ++ip)
    {
        vector slip(uP[3*ip] - P.v[3*ip], uP[3*ip + 1] - P.v[3*ip + 1], uP[3*ip + 2] - P.v[3*ip + 2]);
        beta_[ip] = beta(law_, 2*P.radius[ip], epsP[ip], mag(slip), rhoF_, mu);
        betaSum += beta_[ip];
        const vector vp(P.v[3*ip], P.v[3*ip + 1], P.v[3*ip + 2]);
        for (label q = 0; q < F_; ++q)
        {
            const label c = qCell_[size_t(ip)*F_ + q];
            if (c < 0) continue;
            const scalar w = qWeight_[size_t(ip)*F_ + q];
            kSum[c] += w*beta_[ip];
            kvSum[c] += w*beta_[ip]*vp;
        }
    }
    assertBalance("deposited drag coefficient = particle drag coefficient", gSum(kSum), betaSum,
                  betaSum, 1e-10);
    kRaw_.primitiveFieldRef() = kSum/mesh_.V().field();
    kvRaw_.primitiveFieldRef() = kvSum/mesh_.V().field();
    kRaw_.correctBoundaryConditions();
    kvRaw_.correctBoundaryConditions();
    kernel_.smooth(Ksl, kRaw_);         // Ksl's last value is the first guess
    kernel_.smooth(kv_, kvRaw_);
    assertBalance("smoothed drag coefficient = particle drag coefficient",
                  gSum(Ksl.primitiveField()*mesh_.V().field()), betaSum, betaSum, 1e-8);
    Us.primitiveFieldRef() = kv_.primitiveField()/max(Ksl.primitiveField(), VSMALL);
    Us.correctBoundaryConditions();
}


void ParticleCoupling::forces
(
    const ParticleState& P, const volVectorField& U, const volScalarField& eps,
    const volScalarField& p, const vector& G
)
{
    smoothFluidVelocity(U);
    std::vector<double> uP, gradpP, epsP;
    const tmp<volVectorField> gradp(pressureGradient(p));
    interpolate(Uk_, eps, &gradp(), uP, gradpP, epsP);
    fluidAtParticle_ = uP;
    epsAtParticle_ = epsP;
    for (label ip = 0; ip < nP_; ++ip)
    {
        const scalar Vp = sphereVolume(P.radius[ip]);
        for (direction k = 0; k < 3; ++k)
        {
            const scalar fd = beta_[ip]*(uP[3*ip + k] - P.v[3*ip + k]);
            dragForce_[3*ip + k] = fd;
            force_[3*ip + k] = fd - Vp*(rhoF_*gradpP[3*ip + k] + G[k]);
        }
    }
}


void ParticleCoupling::checkExchange
(
    const volScalarField& Ksl, const volVectorField& Us, const volVectorField& U
) const
{
    // scale: sum of |drag|, floored by the drag of a negligible slip (1e-9 m/s) so that a fluid
    // and particles at rest (round-off forces) pass
    vector dragSum(Zero);
    scalar scale = 0.0;
    for (label ip = 0; ip < nP_; ++ip)
    {
        const vector fd(dragForce_[3*ip], dragForce_[3*ip + 1], dragForce_[3*ip + 2]);
        dragSum += fd;
        scale += mag(fd) + 1e-9*beta_[ip];
    }
    const vector sourceSum = gSum(Ksl.primitiveField()*(Us.primitiveField() - U.primitiveField())
                                  *mesh_.V().field());
    for (direction k = 0; k < 3; ++k)
    {
        assertBalance("particle drag = - fluid momentum source", dragSum[k], -sourceSum[k],
                      scale, 1e-10);
    }
}


// In a cell beside a zero-gradient pressure boundary (walls, inlet) the Gauss gradient sees
// p_face = p_cell and halves the normal component; a bed resting there would lose half its
// pressure support.  There the normal component is replaced by the one-sided difference with the
// next interior cell (kept as is if that cell is on another rank).
tmp<volVectorField> ParticleCoupling::pressureGradient(const volScalarField& p) const
{
    tmp<volVectorField> tg(fvc::grad(p));
    volVectorField& g = tg.ref();
    forAll(mesh_.boundary(), patchi)
    {
        const fvPatch& pp = mesh_.boundary()[patchi];
        if (pp.coupled() || p.boundaryField()[patchi].fixesValue()) continue;
        const labelUList& fc = pp.faceCells();
        const vectorField nf(pp.nf());
        forAll(fc, f)
        {
            const label c = fc[f];
            direction a = 0;
            for (direction k = 1; k < 3; ++k) if (mag(nf[f][k]) > mag(nf[f][a])) a = k;
            const scalar h = lattice_.spacing(a);
            const scalar sgn = nf[f][a] > 0 ? 1.0 : -1.0;
            vector xin = mesh_.C()[c];
            xin[a] -= sgn*h;
            const label c2 = lattice_.cell(xin);
            if (c2 >= 0 && c2 != c) g[c][a] = sgn*(p[c] - p[c2])/h;
        }
    }
    return tg;
}

} // namespace cfddem
