// seriesOutput.H -- the raw SI series of cfddemFoam, written by the master rank:
//   particles.csv  every particle at every output time (position, velocity, fluid at the particle, force)
//   fluid.csv      flux, divergence, void-fraction range, exchange sums, patch-mean pressures and
//                  their time integrals over every step (time averages of a pressure that
//                  fluctuates from step to step need every step, not the output samples)
#ifndef cfddem_seriesOutput_H
#define cfddem_seriesOutput_H

#include "fvCFD.H"
#include "OFstream.H"
#include "cartesianLookup.H"
#include "ParticleCoupling.H"

namespace cfddem
{

class SeriesOutput
{
public:
    SeriesOutput(const fvMesh& mesh, const CartesianLookup& lattice, const fileName& dir,
                 scalar rhoF, scalar flowLength, label flowAxis, const volScalarField& p)
    :
        mesh_(mesh), lattice_(lattice), rhoF_(rhoF), flowLength_(flowLength), flowAxis_(flowAxis)
    {
        if (Pstream::master())
        {
            mkDir(dir);
            particleOut_.reset(new OFstream(dir/"particles.csv"));
            particleOut_().precision(12);
            particleOut_() << "t_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,density,ufx,ufy,ufz,eps,fx,fy,fz" << nl;
            fluidOut_.reset(new OFstream(dir/"fluid.csv"));
            fluidOut_().precision(17);
            fluidOut_() << "t_s,dt_s,flux_m3_s,max_div_1_s,eps_min,eps_max,"
                           "drag_sum_x,drag_sum_y,drag_sum_z,source_sum_x,source_sum_y,source_sum_z,"
                           "pforce_sum_x,pforce_sum_y,pforce_sum_z";
            forAll(mesh.boundary(), patchi)
            {
                if (!mesh.boundary()[patchi].coupled())
                    fluidOut_() << ",p_mean_Pa_" << mesh.boundary()[patchi].name();
            }
            forAll(mesh.boundary(), patchi)
            {
                if (!mesh.boundary()[patchi].coupled())
                    fluidOut_() << ",p_integral_Pa_s_" << mesh.boundary()[patchi].name();
            }
            fluidOut_() << nl;
        }
        pIntegral_.setSize(patchPressures(p).size(), 0.0);
    }

    // add this step's patch pressures to their time integrals
    void accumulate(const volScalarField& p, scalar dt)
    {
        const List<scalar> pNow(patchPressures(p));
        forAll(pIntegral_, i) pIntegral_[i] += pNow[i]*dt;
    }

    void write(scalar t, scalar dt, scalar maxDiv, const ParticleState& P, const ParticleCoupling& coupling,
               const volVectorField& U, const volScalarField& eps, const volScalarField& p,
               const volScalarField& Ksl, const volVectorField& Us)
    {
        const label nP = P.n;
        const std::vector<double>& force = coupling.force();
        const std::vector<double>& dragForce = coupling.dragForce();
        if (Pstream::master())
        {
            const std::vector<double>& uf = coupling.fluidVelocity();
            const std::vector<double>& epsP = coupling.voidFractionAtParticles();
            OFstream& o = particleOut_();
            for (label ip = 0; ip < nP; ++ip)
            {
                o << t << ',' << ip + 1;
                for (direction k = 0; k < 3; ++k) o << ',' << P.xUnwrapped[3*ip + k];
                for (direction k = 0; k < 3; ++k) o << ',' << P.v[3*ip + k];
                for (direction k = 0; k < 3; ++k) o << ',' << P.omega[3*ip + k];
                o << ',' << P.radius[ip] << ',' << P.density[ip];
                for (direction k = 0; k < 3; ++k) o << ',' << uf[3*ip + k];
                o << ',' << epsP[ip];
                for (direction k = 0; k < 3; ++k) o << ',' << force[3*ip + k];
                o << nl;
            }
        }
        const scalar flux = gSum(eps.primitiveField()*U.primitiveField().component(flowAxis_)
                                 *mesh_.V().field())/flowLength_;
        // exchange diagnostics: drag on particles vs fluid momentum source, same state
        vector dragSum(Zero), pforceSum(Zero);
        for (label ip = 0; ip < nP; ++ip)
        {
            dragSum += vector(dragForce[3*ip], dragForce[3*ip + 1], dragForce[3*ip + 2]);
            pforceSum += vector(force[3*ip], force[3*ip + 1], force[3*ip + 2])
                       - vector(dragForce[3*ip], dragForce[3*ip + 1], dragForce[3*ip + 2]);
        }
        const vector sourceSum = gSum(Ksl.primitiveField()*(Us.primitiveField() - U.primitiveField())
                                      *mesh_.V().field());
        const List<scalar> pMeans(patchPressures(p));
        const scalar epsLo = gMin(eps.primitiveField());   // collectives: all ranks
        const scalar epsHi = gMax(eps.primitiveField());
        if (Pstream::master())
        {
            OFstream& o = fluidOut_();
            o << t << ',' << dt << ',' << flux << ',' << maxDiv << ',' << epsLo << ',' << epsHi;
            for (direction k = 0; k < 3; ++k) o << ',' << dragSum[k];
            for (direction k = 0; k < 3; ++k) o << ',' << sourceSum[k];
            for (direction k = 0; k < 3; ++k) o << ',' << pforceSum[k];
            forAll(pMeans, i) o << ',' << pMeans[i];
            forAll(pIntegral_, i) o << ',' << pIntegral_[i];
            o << nl;
            o.flush();
            particleOut_().flush();
        }
    }

private:
    // patch-mean pressures (Pa), same list on every rank (sizes may be 0).  At zero-gradient
    // patches p_face is extrapolated linearly from the two cells inside
    // (p_face = p_c + (p_c - p_c2)/2), not taken as the cell value half a cell away.
    List<scalar> patchPressures(const volScalarField& p) const
    {
        List<scalar> out;
        forAll(mesh_.boundary(), patchi)
        {
            const fvPatch& pp = mesh_.boundary()[patchi];
            if (pp.coupled()) continue;
            scalarField pf(p.boundaryField()[patchi]);
            if (!p.boundaryField()[patchi].fixesValue())
            {
                const labelUList& fc = pp.faceCells();
                const vectorField nf(pp.nf());
                forAll(fc, f)
                {
                    direction a = 0;
                    for (direction k = 1; k < 3; ++k) if (mag(nf[f][k]) > mag(nf[f][a])) a = k;
                    vector xin = mesh_.C()[fc[f]];
                    xin[a] -= (nf[f][a] > 0 ? 1.0 : -1.0)*lattice_.spacing(a);
                    const label c2 = lattice_.cell(xin);
                    if (c2 >= 0 && c2 != fc[f]) pf[f] = p[fc[f]] + 0.5*(p[fc[f]] - p[c2]);
                }
            }
            out.append(rhoF_*gSum(pf*pp.magSf())/gSum(pp.magSf()));
        }
        return out;
    }

    const fvMesh& mesh_;
    const CartesianLookup& lattice_;
    const scalar rhoF_;
    const scalar flowLength_;
    const label flowAxis_;
    autoPtr<OFstream> particleOut_, fluidOut_;
    List<scalar> pIntegral_;
};

} // namespace cfddem

#endif
