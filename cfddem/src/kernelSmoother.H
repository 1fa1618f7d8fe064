// kernelSmoother.H -- the averaging kernel of the coupling: diffusion over the smoothing length l
// (diffusion-based coarse graining; Sun & Xiao, Int. J. Multiphase Flow 72 (2015) 233;
// Capecelatro & Desjardins, J. Comput. Phys. 238 (2013) 1).  df/dtau = lap(f) is integrated
// from f_raw over tau = (l/2)^2 in n explicit Euler steps, dtau = tau/n <= h_min^2/8
// (no flux through walls, periodic across cyclics, exchanged across processor patches).  On the
// uniform block mesh this is a random walk on the lattice: the kernel is Gaussian-like with
// variance exactly 2 tau per axis whatever the cell, positive (centre weight >= 1/4),
// conservative (sum f V = sum f_raw V) and self-adjoint (sum S(a) b V = sum a S(b) V) to
// round-off, so depositing with S and interpolating from S(field) keep the momentum exchange
// conservative to round-off.  Its width is l, not the cell: cells may be smaller than a particle.
// (An implicit solve f - tau lap f = f_raw, the Helmholtz kernel, has a 1/r singularity at the
// centre, so a particle's own contribution to its void fraction depends on the cell: measured
// 1.6 % in the settling velocity between cells of 0.5 d and 2 d; it also needed 28 PCG
// iterations per field to reach a round-off exchange.)
#ifndef cfddem_kernelSmoother_H
#define cfddem_kernelSmoother_H

#include "fvCFD.H"

namespace cfddem
{

class KernelSmoother
{
public:
    // shape: a field with the kernel's boundary types (the void fraction: zero gradient/cyclic)
    KernelSmoother(const volScalarField& shape, scalar smoothingLength, scalar minSpacing)
    :
        mesh_(shape.mesh()),
        steps_(max(label(1), label(std::ceil(sqr(0.5*smoothingLength)/(sqr(minSpacing)/8) - 1e-9)))),
        dtau_(sqr(0.5*smoothingLength)/steps_),
        coeff_(mesh_.magSf()*mesh_.deltaCoeffs()),
        scalarWork_(IOobject("kernelWork", mesh_.time().timeName(), mesh_), shape),
        vectorWork_(IOobject("kernelWorkVector", mesh_.time().timeName(), mesh_), mesh_,
                    dimensionedVector("0", dimless, Zero), shape.boundaryField().types())
    {
        Info<< "coupling kernel: diffusion over (l/2)^2 = " << sqr(0.5*smoothingLength)
            << " m^2 in " << steps_ << " explicit steps" << endl;
    }

    label steps() const { return steps_; }

    // f := S(raw) (internal fields), then f's own boundary conditions
    void smooth(volScalarField& f, const volScalarField& raw) const
    {
        diffuse(scalarWork_, raw.primitiveField());
        f.primitiveFieldRef() = scalarWork_.primitiveField();
        f.correctBoundaryConditions();
    }

    void smooth(volVectorField& f, const volVectorField& raw) const
    {
        diffuse(vectorWork_, raw.primitiveField());
        f.primitiveFieldRef() = vectorWork_.primitiveField();
        f.correctBoundaryConditions();
    }

private:
    template<class Type>
    void diffuse(GeometricField<Type, fvPatchField, volMesh>& work, const Field<Type>& raw) const
    {
        const labelUList& own = mesh_.owner();
        const labelUList& nei = mesh_.neighbour();
        const scalarField& c = coeff_.primitiveField();
        const scalarField rV(dtau_/mesh_.V().field());
        Field<Type>& psi = work.primitiveFieldRef();
        psi = raw;
        Field<Type> lap(psi.size());
        for (label step = 0; step < steps_; ++step)
        {
            work.correctBoundaryConditions();           // cyclic / processor neighbours
            lap = Zero;
            forAll(own, f)
            {
                const Type flux = c[f]*(psi[nei[f]] - psi[own[f]]);
                lap[own[f]] += flux;
                lap[nei[f]] -= flux;
            }
            forAll(work.boundaryField(), patchi)
            {
                const fvPatchField<Type>& pf = work.boundaryField()[patchi];
                if (!pf.coupled()) continue;            // walls: no flux (zero gradient)
                const Field<Type> pnf(pf.patchNeighbourField());
                const labelUList& fc = mesh_.boundary()[patchi].faceCells();
                const scalarField& cb = coeff_.boundaryField()[patchi];
                forAll(fc, i) lap[fc[i]] += cb[i]*(pnf[i] - psi[fc[i]]);
            }
            forAll(psi, i) psi[i] += rV[i]*lap[i];
        }
    }

    const fvMesh& mesh_;
    const label steps_;
    const scalar dtau_;
    const surfaceScalarField coeff_;      // |S_f| / |d|: face coefficient of V lap(.)
    mutable volScalarField scalarWork_;   // carry the kernel's boundary types
    mutable volVectorField vectorWork_;
};

} // namespace cfddem

#endif
