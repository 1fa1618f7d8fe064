// demLink.C -- LIGGGHTS (3.8, Debian's libliggghts.so.3) driven through its C++ library interface.
#include "demLink.H"

#include "lammps.h"
#include "input.h"
#include "atom.h"
#include "domain.h"
#include "modify.h"
#include "fix.h"
#include "update.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace cfddem
{

static LAMMPS_NS::LAMMPS* L(void* p) { return static_cast<LAMMPS_NS::LAMMPS*>(p); }

DemLink::DemLink(const std::string& inputScript, MPI_Comm comm, const std::string& logFile)
:
    lmp_(nullptr), comm_(comm), firstRun_(true)
{
    std::vector<std::string> args = {"liggghts", "-log", logFile, "-echo", "none", "-screen", "log.liggghts.screen"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(&a[0]);
    lmp_ = new LAMMPS_NS::LAMMPS(static_cast<int>(argv.size()), argv.data(), comm);
    L(lmp_)->input->file(inputScript.c_str());
    if (!dragForceArray() && nGlobal() > 0)
    {
        throw std::runtime_error("LIGGGHTS input defines no 'fix couple/cfd/force' (no dragforce)");
    }
}

DemLink::~DemLink()
{
    delete L(lmp_);
}

void DemLink::command(const std::string& line)
{
    L(lmp_)->input->one(line.c_str());
}

int DemLink::nGlobal() const
{
    return static_cast<int>(L(lmp_)->atom->natoms);
}

double DemLink::timestep() const
{
    return L(lmp_)->update->dt;
}

double** DemLink::dragForceArray() const
{
    LAMMPS_NS::Fix* f = L(lmp_)->modify->find_fix_property
        ("dragforce", "property/atom", "vector", 0, 0, "cfddem", false);
    return f ? f->array_atom : nullptr;
}

void DemLink::gather(ParticleState& s) const
{
    LAMMPS_NS::LAMMPS* lmp = L(lmp_);
    LAMMPS_NS::Atom* atom = lmp->atom;
    const int n = nGlobal();
    s.n = n;
    // 16 doubles per particle, summed over ranks (each atom lives on exactly one rank)
    std::vector<double> buf(16*static_cast<size_t>(n), 0.0);
    for (int i = 0; i < atom->nlocal; ++i)
    {
        const long id = static_cast<long>(atom->tag[i]);
        if (id < 1 || id > n)
        {
            throw std::runtime_error("LIGGGHTS atom id outside 1..N (ids must be contiguous)");
        }
        double* b = &buf[16*(id - 1)];
        double xu[3];
        lmp->domain->unmap(atom->x[i], atom->image[i], xu);
        for (int k = 0; k < 3; ++k)
        {
            b[k] = atom->x[i][k];
            b[3 + k] = xu[k];
            b[6 + k] = atom->v[i][k];
            b[9 + k] = atom->omega[i][k];
        }
        b[12] = atom->radius[i];
        b[13] = atom->rmass[i]/(4.0/3.0*M_PI*atom->radius[i]*atom->radius[i]*atom->radius[i]);
        b[14] = 1.0;   // presence count, checked below
    }
    MPI_Allreduce(MPI_IN_PLACE, buf.data(), static_cast<int>(buf.size()), MPI_DOUBLE, MPI_SUM, comm_);
    s.x.resize(3*n); s.xUnwrapped.resize(3*n); s.v.resize(3*n); s.omega.resize(3*n);
    s.radius.resize(n); s.density.resize(n);
    for (int p = 0; p < n; ++p)
    {
        const double* b = &buf[16*p];
        if (b[14] != 1.0)
        {
            throw std::runtime_error("particle id " + std::to_string(p + 1) + " found on "
                + std::to_string(b[14]) + " ranks (lost particle?)");
        }
        for (int k = 0; k < 3; ++k)
        {
            s.x[3*p + k] = b[k];
            s.xUnwrapped[3*p + k] = b[3 + k];
            s.v[3*p + k] = b[6 + k];
            s.omega[3*p + k] = b[9 + k];
        }
        s.radius[p] = b[12];
        s.density[p] = b[13];
    }
}

void DemLink::setCouplingForce(const std::vector<double>& F)
{
    LAMMPS_NS::Atom* atom = L(lmp_)->atom;
    double** drag = dragForceArray();   // re-fetched: the array moves when atoms migrate
    if (!drag) return;
    for (int i = 0; i < atom->nlocal; ++i)
    {
        const long id = static_cast<long>(atom->tag[i]);
        for (int k = 0; k < 3; ++k)
        {
            const double fNew = F[3*(id - 1) + k];
            atom->f[i][k] += fNew - drag[i][k];
            drag[i][k] = fNew;
        }
    }
}

void DemLink::run(int nSteps)
{
    char line[128];
    // the first run does the set-up (neighbour lists, forces); later runs continue without it
    std::snprintf(line, sizeof(line), "run %d %s", nSteps, firstRun_ ? "post no" : "pre no post no");
    firstRun_ = false;
    L(lmp_)->input->one(line);
}

} // namespace cfddem
