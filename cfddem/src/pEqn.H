// PISO corrector with the eps-weighted Rhie-Chow flux:
//   phi = flux(eps HbyA) + interpolate(eps rAU) ddtCorr(eps, U, phi) - (eps^2 rAU)_f snGrad p,
//   div(phi) + d(eps)/dt = 0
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
