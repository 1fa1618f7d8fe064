// particles -> raw void fraction, smoothed by an implicit diffusion over the smoothing length:
//   eps - (l/2)^2 lap(eps) = eps_raw   (zero gradient at walls; conservative), clipped to [epsMin, 1]
coupling.voidFraction(P, epsRaw);
{
    fvScalarMatrix smoothEqn(fvm::Sp(dimensionedScalar("one", dimless, 1.0), voidfraction)
                             - fvm::laplacian(smoothD, voidfraction) == epsRaw);
    smoothEqn.solve(mesh.solver("voidfraction"));
}
voidfraction.primitiveFieldRef() = max(min(voidfraction.primitiveField(), 1.0), epsMin);
voidfraction.correctBoundaryConditions();
// fixed superficial inflow (verification cases): interstitial velocity = U_s / eps there
if (inflowPatch >= 0)
{
    fvPatchVectorField& Ub = U.boundaryFieldRef()[inflowPatch];
    const scalarField& epsB = voidfraction.boundaryField()[inflowPatch];
    Ub == vectorField(epsB.size(), inflowVelocity)/epsB;
}
