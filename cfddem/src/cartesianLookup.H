// cartesianLookup.H -- point location on the uniform Cartesian block mesh casegen writes, and
// the quadrature points that represent a sphere.
//
// The mesh must be a uniform Cartesian block: a point's cell is then found in O(1) from a global
// (i, j, k) -> local cell table, on every rank of a decomposed case.
#ifndef cfddem_cartesianLookup_H
#define cfddem_cartesianLookup_H

#include "fvCFD.H"
#include <vector>

namespace cfddem
{

class CartesianLookup
{
public:
    CartesianLookup(const fvMesh& mesh, const vector& lo, const vector& hi,
                    const Vector<label>& n, const Vector<bool>& periodic)
    :
        lo_(lo), hi_(hi), n_(n), periodic_(periodic), table_(n.x()*n.y()*n.z(), -1)
    {
        for (direction k = 0; k < 3; ++k) h_[k] = (hi[k] - lo[k])/n[k];
        const vectorField& C = mesh.C().primitiveField();
        forAll(C, celli)
        {
            Vector<label> ijk;
            for (direction k = 0; k < 3; ++k)
            {
                const scalar s = (C[celli][k] - lo[k])/h_[k] - 0.5;
                ijk[k] = label(std::floor(s + 0.5));
                if (mag(s - ijk[k]) > 1e-6 || ijk[k] < 0 || ijk[k] >= n[k])
                {
                    FatalErrorInFunction << "cell " << celli << " centre " << C[celli]
                        << " is not on the uniform lattice " << lo << " .. " << hi << " / " << n
                        << nl << "cfddemFoam needs the Cartesian block mesh written by casegen"
                        << exit(FatalError);
                }
            }
            table_[ijk.x() + n.x()*(ijk.y() + n.y()*ijk.z())] = celli;
        }
        const scalar hVol = h_[0]*h_[1]*h_[2];
        forAll(mesh.V(), celli)
        {
            if (mag(mesh.V()[celli] - hVol) > 1e-6*hVol)
            {
                FatalErrorInFunction << "cell " << celli << " volume " << mesh.V()[celli]
                    << " differs from the lattice cell volume " << hVol << exit(FatalError);
            }
        }
    }

    // local cell holding point p (periodic axes wrapped), -1 if outside or on another rank
    label cell(const vector& p) const
    {
        label g[3];
        for (direction k = 0; k < 3; ++k)
        {
            scalar s = (p[k] - lo_[k])/h_[k];
            if (periodic_[k])
            {
                s -= n_[k]*std::floor(s/n_[k]);
            }
            else if (s < 0 || s >= n_[k])
            {
                return -1;
            }
            g[k] = std::min(label(s), n_[k] - 1);
        }
        return table_[g[0] + n_.x()*(g[1] + n_.y()*g[2])];
    }

    // Cloud-in-cell (trilinear) weights of point p over the 8 nearest cell centres, so a
    // particle's footprint changes continuously as it moves (a sharp cell assignment makes the
    // void fraction jump when a point crosses a face, and d(eps)/dt then kicks the pressure).
    // Wall axes: weights beyond the first/last cell centre are folded onto that cell.
    // Periodic axes wrap.  Cells on other ranks get -1.  Returns false if p is outside the box.
    bool cic(const vector& p, label cells[8], scalar weights[8]) const
    {
        label i0[3], i1[3];
        scalar f[3];
        for (direction k = 0; k < 3; ++k)
        {
            scalar s = (p[k] - lo_[k])/h_[k];
            if (periodic_[k])
            {
                s -= n_[k]*std::floor(s/n_[k]);
            }
            else if (s < 0 || s > n_[k])
            {
                return false;
            }
            s -= 0.5;                       // relative to cell centres
            const label a = label(std::floor(s));
            f[k] = s - a;
            i0[k] = a;
            i1[k] = a + 1;
            if (periodic_[k])
            {
                i0[k] = (i0[k] + n_[k]) % n_[k];
                i1[k] = i1[k] % n_[k];
            }
            else
            {
                i0[k] = std::max(label(0), std::min(i0[k], n_[k] - 1));
                i1[k] = std::max(label(0), std::min(i1[k], n_[k] - 1));
            }
        }
        label c = 0;
        for (label a = 0; a < 2; ++a)
            for (label b = 0; b < 2; ++b)
                for (label e = 0; e < 2; ++e)
                {
                    const label gx = a ? i1[0] : i0[0];
                    const label gy = b ? i1[1] : i0[1];
                    const label gz = e ? i1[2] : i0[2];
                    weights[c] = (a ? f[0] : 1 - f[0])*(b ? f[1] : 1 - f[1])*(e ? f[2] : 1 - f[2]);
                    cells[c] = table_[gx + n_.x()*(gy + n_.y()*gz)];
                    ++c;
                }
        return true;
    }

    scalar cellVolume() const { return h_[0]*h_[1]*h_[2]; }
    scalar spacing(direction k) const { return h_[k]; }
    scalar minSpacing() const { return min(h_[0], min(h_[1], h_[2])); }

private:
    vector lo_, hi_, h_;
    Vector<label> n_;
    Vector<bool> periodic_;
    std::vector<label> table_;
};


// unit-sphere quadrature points: centres of a k^3 lattice on [-1, 1]^3 inside the unit ball
inline std::vector<vector> sphereQuadrature(label k)
{
    std::vector<vector> pts;
    for (label i = 0; i < k; ++i)
        for (label j = 0; j < k; ++j)
            for (label l = 0; l < k; ++l)
            {
                vector q(-1 + (2*i + 1.0)/k, -1 + (2*j + 1.0)/k, -1 + (2*l + 1.0)/k);
                if (magSqr(q) <= 1.0) pts.push_back(q);
            }
    return pts;
}

} // namespace cfddem

#endif
