// forcingEvents.H -- the forcing state from t = 0 and after every case event (SI), applied at
// the start of the first CFD step whose start time is at or after the event time.
#ifndef cfddem_forcingEvents_H
#define cfddem_forcingEvents_H

#include "fvCFD.H"
#include "demLink.H"

#include <sstream>
#include <vector>

namespace cfddem
{

struct EventState
{
    scalar time;
    vector gravity;        // m/s^2
    vector meanGradient;   // Pa/m (grad p_mean)
    scalar nu;             // m^2/s
    scalar rhoParticle;    // kg/m^3
};

class ForcingEvents
{
public:
    // dict: e0, e1, ... in time order; e0 is the state at time 0
    explicit ForcingEvents(const dictionary& dict)
    :
        next_(0)
    {
        for (label i = 0; dict.found("e" + Foam::name(i)); ++i)
        {
            const dictionary& d = dict.subDict("e" + Foam::name(i));
            EventState e;
            e.time = readScalar(d.lookup("time"));
            e.gravity = vector(d.lookup("gravity"));
            e.meanGradient = vector(d.lookup("meanPressureGradient"));
            e.nu = readScalar(d.lookup("nu"));
            e.rhoParticle = readScalar(d.lookup("rhoParticle"));
            states_.push_back(e);
        }
        if (states_.empty() || states_[0].time > 0)
        {
            FatalErrorInFunction << "events must start with the state at time 0" << exit(FatalError);
        }
    }

    const EventState& initial() const { return states_[0]; }

    // apply every state due at time t: fluid viscosity, mean gradient G/rho_f, particle density
    // and excess-mass gravity |g| (1 - rho_f/rho_p) in LIGGGHTS
    void apply(scalar t, scalar dt, scalar rhoF, int nParticles, dimensionedScalar& nu,
               dimensionedVector& Gk, DemLink& dem)
    {
        while (next_ < states_.size() && states_[next_].time <= t + 1e-12*dt)
        {
            const EventState& e = states_[next_];
            nu.value() = e.nu;
            Gk.value() = e.meanGradient/rhoF;
            const scalar gMag = mag(e.gravity)*(1.0 - rhoF/e.rhoParticle);
            dem.command("unfix cfddem_gravity");
            std::ostringstream s;
            s.precision(17);
            s << "set group all density " << e.rhoParticle;
            if (nParticles > 0) dem.command(s.str());   // 'set' refuses an empty system
            std::ostringstream g;
            g.precision(17);
            const vector dir = mag(e.gravity) > 0 ? e.gravity/mag(e.gravity) : vector(0, 0, -1);
            const scalar sgn = gMag >= 0 ? 1 : -1;
            g << "fix cfddem_gravity all gravity " << std::fabs(gMag) << " vector "
              << sgn*dir.x() << " " << sgn*dir.y() << " " << sgn*dir.z();
            dem.command(g.str());
            Info<< "event at t = " << e.time << " s: g = " << e.gravity << " m/s^2, G = "
                << e.meanGradient << " Pa/m, nu = " << e.nu << " m^2/s, rho_p = "
                << e.rhoParticle << " kg/m^3" << endl;
            ++next_;
        }
    }

private:
    std::vector<EventState> states_;
    size_t next_;
};

} // namespace cfddem

#endif
