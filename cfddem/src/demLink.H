// demLink.H -- the LIGGGHTS side of cfddemFoam, kept in its own translation unit so that no
// LIGGGHTS header meets an OpenFOAM header (both define short macros and common names).
//
// Particle data cross this interface as arrays indexed by atom id - 1 (ids are 1..N and fixed:
// the case file creates every particle at t = 0 and none is inserted or deleted).  LIGGGHTS'
// local atom order changes as atoms migrate or are sorted, so every access maps by id.
#ifndef cfddem_demLink_H
#define cfddem_demLink_H

#include <mpi.h>
#include <string>
#include <vector>

namespace cfddem
{

struct ParticleState
{
    int n = 0;                       // global number of particles
    std::vector<double> x;           // 3n, wrapped into the box (m)
    std::vector<double> xUnwrapped;  // 3n, continuous across periodic boundaries (m)
    std::vector<double> v;           // 3n (m/s)
    std::vector<double> omega;       // 3n (1/s)
    std::vector<double> radius;      // n  (m)
    std::vector<double> density;     // n  (kg/m^3)
};

class DemLink
{
public:
    // Opens LIGGGHTS on comm and executes the input script (which must define the couple/cfd
    // fixes); then runs 0 steps so that every per-atom array exists.
    DemLink(const std::string& inputScript, MPI_Comm comm, const std::string& logFile);
    ~DemLink();

    void command(const std::string& line);      // one LIGGGHTS command
    int nGlobal() const;
    double timestep() const;                    // DEM dt (s)

    // gather the state of all particles on every rank (by id)
    void gather(ParticleState& s) const;

    // Set the per-atom coupling force (3n, by id, N).  LIGGGHTS adds it every step until it is
    // set again.  The force already in LIGGGHTS' f array (used by the first half-kick of the next
    // run, which is started with "pre no") is corrected by (new - old), so no step lags.
    void setCouplingForce(const std::vector<double>& forceById);

    // advance nSteps DEM steps
    void run(int nSteps);

private:
    void* lmp_;          // LAMMPS_NS::LAMMPS*
    MPI_Comm comm_;
    bool firstRun_;
    double** dragForceArray() const;
};

} // namespace cfddem

#endif
