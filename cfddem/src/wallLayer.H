// wallLayer.H -- the fluid's diffusivity on no-slip wall faces (cfddem.wall_layer).
//
// Near a wall inside a bed, the momentum balance of UEqn.H reduces to Brinkman's equation
//     eps nu U'' = (Ksl/rho_f) (U - U_inf),
// whose wall layer U = U_inf (1 - exp(-y/delta)) has the thickness delta = sqrt(eps nu rho_f / Ksl)
// (Brinkman 1949): about 0.1 cm under the thesis slugs, the size of a cell.  The cell-centred
// scheme takes the wall shear as eps nu U_P / y_P, too small unless y_P << delta, so the slug speed
// converges slowly with the cell (docs/trials/cfddem-wall-layer/README.md).
//   resolved  the mesh alone (the scheme as it was);
//   brinkman  the wall face's diffusivity times s / (1 - exp(-s)), s = y_P / delta: the layer's exact
//             shear for the first cell's U_P.  The factor -> 1 where the cell resolves the layer
//             (y_P << delta) or there is no bed (Ksl -> 0), so both converge to the same solution.
#ifndef cfddem_wallLayer_H
#define cfddem_wallLayer_H

#include "fvCFD.H"

namespace cfddem
{

inline bool wallLayerIsBrinkman(const word& name)
{
    if (name != "resolved" && name != "brinkman")
    {
        FatalErrorInFunction << "wallLayer " << name << ": expected resolved or brinkman"
            << exit(FatalError);
    }
    return name == "brinkman";
}

// The layer's shear factor s / (1 - e^-s) (-> 1 + s/2 as s -> 0).
inline scalar brinkmanFactor(scalar s)
{
    return s < 1e-6 ? 1.0 + 0.5*s : s/(1.0 - Foam::exp(-s));
}

// epsNu = nu eps (kinematic), with its no-slip wall faces raised by the Brinkman factor if asked.
inline tmp<volScalarField> wallDiffusivity
(
    const tmp<volScalarField>& epsNu, const volVectorField& U, const volScalarField& Ksl,
    scalar rhoF, bool brinkman
)
{
    tmp<volScalarField> tg(new volScalarField("epsNu", epsNu));
    if (!brinkman) return tg;
    volScalarField& g = tg.ref();
    forAll(U.boundaryField(), patchi)
    {
        if (U.boundaryField()[patchi].type() != "noSlip") continue;
        const fvPatch& wall = U.mesh().boundary()[patchi];
        const labelUList& cells = wall.faceCells();
        const scalarField yP(1.0/wall.deltaCoeffs());
        scalarField& gw = g.boundaryFieldRef()[patchi];
        forAll(gw, facei)
        {
            const label c = cells[facei];
            const scalar K = Ksl[c]/rhoF;                      // 1/s
            if (K <= 0) continue;
            gw[facei] *= brinkmanFactor(yP[facei]*Foam::sqrt(K/g[c]));   // g[c] = eps nu
        }
    }
    return tg;
}

} // namespace cfddem

#endif
