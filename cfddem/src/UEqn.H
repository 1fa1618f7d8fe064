// VANS momentum ("model A"), drag implicit in U
fvVectorMatrix UEqn
(
    fvm::ddt(voidfraction, U)
  + fvm::div(phi, U)
  - fvm::laplacian(wallDiffusivity(nu*voidfraction, U, Ksl, rhoF, brinkmanWall), U)
  - fvc::div(nu*voidfraction*dev2(T(fvc::grad(U))))
 ==
    Ksl/rhoFd*Us - fvm::Sp(Ksl/rhoFd, U) - voidfraction*Gk
);
if (piso.momentumPredictor())
{
    solve(UEqn == -voidfraction*fvc::grad(p));
}
