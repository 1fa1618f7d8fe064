// constant/cfddemProperties: coupling settings (SI) written by cfddem/casegen.py
IOdictionary props
(
    IOobject("cfddemProperties", runTime.constant(), mesh, IOobject::MUST_READ, IOobject::NO_WRITE)
);
const scalar rhoF = readScalar(props.lookup("rhoFluid"));
const label couplingInterval = readLabel(props.lookup("couplingInterval"));
const scalar demDtExpected = readScalar(props.lookup("demTimeStep"));
const DragLaw dragLaw = dragLawFromName(word(props.lookup("drag")));
const scalar smoothingLength = readScalar(props.lookup("smoothingLength"));
const bool brinkmanWall = wallLayerIsBrinkman(word(props.lookup("wallLayer")));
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

// verification cases only: a fixed superficial inflow on one patch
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

ForcingEvents events(props.subDict("events"));
