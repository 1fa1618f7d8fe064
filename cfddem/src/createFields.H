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
volScalarField epsRaw("voidfractionRaw", voidfraction);   // deposited, before smoothing
// fluid's implicit drag (kg/m^3/s; a kernel-smoothed field: the void fraction's patch types) and
// the particle velocity it relaxes to
volScalarField Ksl
(
    IOobject("Ksl", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh, dimensionedScalar("0", dimensionSet(1, -3, -1, 0, 0), 0.0),
    voidfraction.boundaryField().types()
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

dimensionedScalar nu("nu", dimViscosity, events.initial().nu);
dimensionedVector Gk("Gk", dimAcceleration, events.initial().meanGradient/rhoF);   // G/rho_f
const dimensionedScalar rhoFd("rhoF", dimDensity, rhoF);
