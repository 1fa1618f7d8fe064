// ParticleCoupling.H -- the Euler-Lagrange exchange operators of cfddemFoam.
//
// Each sphere is represented by M quadrature points filling it (cell centres of a k x k x k
// lattice over its bounding cube that lie inside the sphere), each spread over the 8 nearest
// cell centres with cloud-in-cell weights; the weights of a sphere are normalised to sum to 1
// over the cells found (all ranks together), so every sphere contributes exactly V_p.  These
// weights w (the particle's footprint) followed by the averaging kernel S (kernelSmoother.H,
// width = the smoothing length, independent of the cell) are used
//   * to distribute the particle volume                    eps = S(1 - sum w V_p / V_c)
//   * to distribute the drag coefficient and momentum      Ksl = S(sum w beta / V_c),
//                                                          Ksl Us = S(sum w beta v / V_c)
//   * to interpolate the fluid velocity to the particle    u_f@p = sum w S(U)
// and, with S self-adjoint, the momentum exchange is conservative to round-off.
// The void fraction (already smoothed) and the pressure gradient are interpolated with w.
//
// Coupling rules are asserted where they can break (FatalError, not a warning): every particle
// lies in the fluid mesh; the deposited solid volume equals the particles' volume; the deposited
// drag coefficient equals the particles' (sum over cells of Ksl V = sum over particles of beta);
// the drag on the particles balances the fluid's momentum source (checkExchange).
#ifndef cfddem_ParticleCoupling_H
#define cfddem_ParticleCoupling_H

#include "fvCFD.H"
#include "cartesianLookup.H"
#include "demLink.H"
#include "dragLaws.H"
#include "kernelSmoother.H"

#include <vector>

namespace cfddem
{

class ParticleCoupling
{
public:
    // smoothingTypes: patch types of the kernel's fields (those of the void fraction)
    ParticleCoupling(const fvMesh& mesh, const CartesianLookup& lattice, const KernelSmoother& kernel,
                     const wordList& smoothingTypes, label quadratureLattice, DragLaw law,
                     scalar rhoFluid, label nParticles);

    // Locate each particle's footprint and write the raw void fraction 1 - solid/V_c to epsRaw.
    void voidFraction(const ParticleState& P, volScalarField& epsRaw);

    // beta_p from the fluid at the particles (U, eps, nu of the current state); fills the fluid's
    // implicit drag Ksl = S(sum w beta / V_c) and the particle velocity it relaxes to,
    // Us = S(sum w beta v / V_c) / Ksl.
    void drag(const ParticleState& P, const volVectorField& U, const volScalarField& eps,
              scalar nu, volScalarField& Ksl, volVectorField& Us);

    // Per-particle force with the beta of the last drag(): drag at the new fluid state plus the
    // resolved and imposed pressure gradients, F = beta (u_f@p - v) - V_p (rho_f grad p@p + G).
    void forces(const ParticleState& P, const volVectorField& U, const volScalarField& eps,
                const volScalarField& p, const vector& G);

    // Assert sum of particle drag = - sum of the fluid momentum source, Ksl (Us - U) V_c.
    void checkExchange(const volScalarField& Ksl, const volVectorField& Us,
                       const volVectorField& U) const;

    // grad p for the particle force (one-sided at zero-gradient pressure boundaries)
    tmp<volVectorField> pressureGradient(const volScalarField& p) const;

    const std::vector<double>& force() const { return force_; }            // 3n, N
    const std::vector<double>& dragForce() const { return dragForce_; }    // 3n, N
    const std::vector<double>& fluidVelocity() const { return fluidAtParticle_; }   // 3n, m/s
    const std::vector<double>& voidFractionAtParticles() const { return epsAtParticle_; }

private:
    // S(U) into Uk_, unless Uk_ already holds S of this U (forces() -> next drag(): U unchanged)
    void smoothFluidVelocity(const volVectorField& U);

    void interpolate(const volVectorField& Uk, const volScalarField& eps, const volVectorField* gradp,
                     std::vector<double>& uP, std::vector<double>& gradpP,
                     std::vector<double>& epsP) const;

    const fvMesh& mesh_;
    const CartesianLookup& lattice_;
    const KernelSmoother& kernel_;
    volScalarField kRaw_;          // sum w beta / V_c, before the kernel
    volVectorField kvRaw_;         // sum w beta v / V_c, before the kernel
    volVectorField kv_;            // S(kvRaw_) = Ksl Us
    volVectorField Uk_;            // S(U): the fluid velocity the particles see
    bool UkCurrent_;
    const std::vector<vector> quad_;
    const label M_;           // quadrature points per particle
    const label F_;           // footprint entries per particle: 8 M
    const DragLaw law_;
    const scalar rhoF_;
    const label nP_;
    std::vector<label> qCell_;      // local cell, -1 if elsewhere
    std::vector<double> qWeight_;   // normalised: sum over all ranks = 1
    std::vector<double> beta_;
    std::vector<double> force_, dragForce_, fluidAtParticle_, epsAtParticle_;
};

} // namespace cfddem

#endif
