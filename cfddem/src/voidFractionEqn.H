// particles -> raw void fraction, smoothed by the kernel (implicit diffusion over the smoothing length):
//   eps - (l/2)^2 lap(eps) = eps_raw   (zero gradient at walls; conservative), clipped to [epsMin, 1]
coupling.voidFraction(P, epsRaw);
kernel.smooth(voidfraction, epsRaw);
voidfraction.primitiveFieldRef() = max(min(voidfraction.primitiveField(), 1.0), epsMin);
voidfraction.correctBoundaryConditions();
// fixed superficial inflow (verification cases): interstitial velocity = U_s / eps there
if (inflowPatch >= 0)
{
    fvPatchVectorField& Ub = U.boundaryFieldRef()[inflowPatch];
    const scalarField& epsB = voidfraction.boundaryField()[inflowPatch];
    Ub == vectorField(epsB.size(), inflowVelocity)/epsB;
}
