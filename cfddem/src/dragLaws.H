// dragLaws.H -- particle drag coefficient beta (N s/m) such that the drag on one sphere is
//     f_d = beta (u_f - v_p),
// u_f the interstitial fluid velocity at the particle, v_p its velocity.  f_d is the drag of the
// "model A" VANS form (Zhou et al., J. Fluid Mech. 661 (2010) 482, set II): it excludes the force
// -V_p grad p of the resolved and imposed pressure gradients, which cfddemFoam adds separately.
// In a homogeneous suspension the total fluid force per sphere is then f_d / eps.
// Reynolds numbers use the superficial slip velocity: Re = rho d eps |u_f - v_p| / mu.
#ifndef cfddem_dragLaws_H
#define cfddem_dragLaws_H

#include <algorithm>
#include <cmath>
#include <string>

namespace cfddem
{

enum class DragLaw { DiFelice, Beetstra, Ergun };

inline DragLaw dragLawFromName(const std::string& s)
{
    if (s == "difelice") return DragLaw::DiFelice;
    if (s == "beetstra") return DragLaw::Beetstra;
    if (s == "ergun") return DragLaw::Ergun;
    throw std::string("unknown drag law '" + s + "' (difelice, beetstra, ergun)");
}

// Di Felice, Int. J. Multiphase Flow 20 (1994) 153: f = 1/2 Cd rho pi r^2 (eps |w|)^2 eps^-chi,
// Cd = (0.63 + 4.8/sqrt(Re))^2, chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2).
// Written as beta = 1/2 rho pi r^2 eps^(2-chi) (0.63 sqrt|w| + 4.8 sqrt(mu/(rho d eps)))^2, which
// equals 1/2 Cd rho pi r^2 eps^(2-chi)|w| and stays finite as |w| -> 0.
inline double betaDiFelice(double d, double eps, double slip, double rho, double mu)
{
    const double Re = std::max(rho*d*eps*slip/mu, 1e-12);
    const double chi = 3.7 - 0.65*std::exp(-0.5*std::pow(1.5 - std::log10(Re), 2));
    const double a = 0.63*std::sqrt(slip) + 4.8*std::sqrt(mu/(rho*d*eps));
    return 0.5*rho*M_PI*0.25*d*d*std::pow(eps, 2.0 - chi)*a*a;
}

// Beetstra, van der Hoef & Kuipers, AIChE J. 53 (2007) 489, eq. (with phi = 1 - eps):
// F = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi))
//   + 0.413 Re/(24 eps^2) (1/eps + 3 eps phi + 8.4 Re^-0.343)/(1 + 10^(3 phi) Re^(-(1 + 4 phi)/2)),
// f = 3 pi mu d eps w F   (F normalised by the Stokes drag at the superficial slip).
inline double betaBeetstra(double d, double eps, double slip, double rho, double mu)
{
    const double phi = 1.0 - eps;
    const double Re = std::max(rho*d*eps*slip/mu, 1e-12);
    const double F = 10.0*phi/(eps*eps) + eps*eps*(1.0 + 1.5*std::sqrt(std::max(phi, 0.0)))
        + 0.413*Re/(24.0*eps*eps)*(1.0/eps + 3.0*eps*phi + 8.4*std::pow(Re, -0.343))
         /(1.0 + std::pow(10.0, 3.0*phi)*std::pow(Re, -0.5*(1.0 + 4.0*phi)));
    return 3.0*M_PI*mu*d*eps*F;
}

// Ergun (1952) as a per-particle drag (the dense branch of Gidaspow 1994), for packed beds only:
// -dp/dx = 150 phi^2 mu U/(eps^3 d^2) + 1.75 phi rho U^2/(eps^3 d) with U = eps w, and in a
// homogeneous bed -dp/dx = n f / eps with n = 6 phi/(pi d^3), so
// beta = (pi d^3/6) (150 phi mu/(eps d^2) + 1.75 rho w/d).
inline double betaErgun(double d, double eps, double slip, double rho, double mu)
{
    const double phi = 1.0 - eps;
    return M_PI*d*d*d/6.0*(150.0*phi*mu/(eps*d*d) + 1.75*rho*slip/d);
}

inline double beta(DragLaw law, double d, double eps, double slip, double rho, double mu)
{
    switch (law)
    {
        case DragLaw::DiFelice: return betaDiFelice(d, eps, slip, rho, mu);
        case DragLaw::Beetstra: return betaBeetstra(d, eps, slip, rho, mu);
        case DragLaw::Ergun: return betaErgun(d, eps, slip, rho, mu);
    }
    return 0.0;
}

} // namespace cfddem

#endif
