"""Fast transform solvers against a sparse direct solve of the same discrete operator.

The sparse operators are assembled here independently, as Kronecker sums of 1-D second-difference
matrices with the boundary rows written out by hand, for every wall/periodic combination."""
import itertools

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from dlm.fluid.fastsolve import HelmholtzSolver, PoissonSolver
from dlm.fluid.grid import Grid
from dlm.fluid.operators import divergence, subtract_gradient
from reference_kernels import laplacian_padded, pad_velocity, padded_shape, wall_velocity

COMBOS = list(itertools.product([False, True], repeat=3))
N = (6, 5, 7)      # odd and even sizes: catches rfft length and DST-I index slips
H = 0.1


def lap1d(n, kind):
    """1-D second difference (times h^2) acting on the unknowns of one axis."""
    if kind == "periodic":
        A = sp.diags([np.ones(n - 1), -2 * np.ones(n), np.ones(n - 1)], [-1, 0, 1]).tolil()
        A[0, n - 1] = 1
        A[n - 1, 0] = 1
        return A.tocsr()
    if kind == "neumann":             # ghost = interior
        A = sp.diags([np.ones(n - 1), -2 * np.ones(n), np.ones(n - 1)], [-1, 0, 1]).tolil()
        A[0, 0] = A[n - 1, n - 1] = -1
        return A.tocsr()
    if kind == "noslip_centre":       # ghost = -interior
        A = sp.diags([np.ones(n - 1), -2 * np.ones(n), np.ones(n - 1)], [-1, 0, 1]).tolil()
        A[0, 0] = A[n - 1, n - 1] = -3
        return A.tocsr()
    m = n - 1                         # 'dirichlet_face': interior faces 1..n-1
    return sp.diags([np.ones(m - 1), -2 * np.ones(m), np.ones(m - 1)], [-1, 0, 1]).tocsr()


def kron3(mats):
    I = [sp.identity(m.shape[0]) for m in mats]
    return (sp.kron(sp.kron(mats[0], I[1]), I[2]) + sp.kron(sp.kron(I[0], mats[1]), I[2])
            + sp.kron(sp.kron(I[0], I[1]), mats[2])).tocsc() / H ** 2


def kinds(walls, comp):
    out = []
    for a in range(3):
        if not walls[a]:
            out.append("periodic")
        elif comp is None:
            out.append("neumann")
        else:
            out.append("dirichlet_face" if a == comp else "noslip_centre")
    return out


@pytest.mark.parametrize("walls", COMBOS)
@pytest.mark.parametrize("comp", [0, 1, 2])
def test_helmholtz_matches_sparse(walls, comp):
    grid = Grid(N, H, walls)
    rng = np.random.default_rng(1)
    f = rng.standard_normal(N)
    if walls[comp]:
        sl = [slice(None)] * 3
        sl[comp] = 0
        f[tuple(sl)] = 0.0
    c = 0.37 * H ** 2
    L = kron3([lap1d(N[a], k) for a, k in enumerate(kinds(walls, comp))])
    sl = [slice(None)] * 3
    if walls[comp]:
        sl[comp] = slice(1, None)
    rhs = f[tuple(sl)]
    ref = spla.spsolve(sp.identity(L.shape[0], format="csc") - c * L, rhs.ravel()).reshape(rhs.shape)
    u = HelmholtzSolver(grid, comp).solve(f.copy(), c)
    assert np.max(np.abs(u[tuple(sl)] - ref)) <= 1e-10 * np.max(np.abs(ref))
    if walls[comp]:
        sl[comp] = 0
        assert np.all(u[tuple(sl)] == 0.0)


@pytest.mark.parametrize("walls", COMBOS)
def test_poisson_matches_sparse(walls):
    grid = Grid(N, H, walls)
    rng = np.random.default_rng(2)
    f = rng.standard_normal(N)
    f -= f.mean()
    L = kron3([lap1d(N[a], k) for a, k in enumerate(kinds(walls, None))]).tolil()
    # pin the null space (constants): replace one equation by the zero-mean condition
    L[0, :] = np.ones(L.shape[1]) / L.shape[1]
    rhs = f.ravel().copy()
    rhs[0] = 0.0
    ref = spla.spsolve(L.tocsc(), rhs).reshape(N)
    phi = PoissonSolver(grid).solve(f.copy())
    assert np.max(np.abs(phi - ref)) <= 1e-10 * np.max(np.abs(ref))


@pytest.mark.parametrize("walls", COMBOS)
def test_explicit_laplacian_is_the_inverted_operator(walls):
    """The Numba stencil (used for diagnostics) is the operator the transforms invert."""
    grid = Grid(N, H, walls)
    rng = np.random.default_rng(3)
    u = wall_velocity(rng, N, walls)
    P = np.zeros(padded_shape(grid))
    lap = laplacian_padded(pad_velocity(u, np.array(walls), P), np.array(walls), H, np.zeros_like(u))
    c = 0.2 * H ** 2
    for a in range(3):
        v = HelmholtzSolver(grid, a).solve((u[a] - c * lap[a]).copy(), c)
        assert np.max(np.abs(v - u[a])) < 1e-11


@pytest.mark.parametrize("walls", COMBOS)
def test_projection_leaves_roundoff_divergence(walls):
    grid = Grid(N, H, walls)
    w = np.array(walls)
    rng = np.random.default_rng(4)
    u = wall_velocity(rng, N, walls)
    div = divergence(u, w, H, np.zeros(N))
    phi = PoissonSolver(grid).solve(div)
    subtract_gradient(u, phi, w, H, 1.0)
    div2 = divergence(u, w, H, np.zeros(N))
    assert np.max(np.abs(div2)) * H / np.max(np.abs(u)) < 1e-12


@pytest.mark.parametrize("walls", COMBOS)
def test_in_place_solves_match_and_out_keeps_the_input(walls):
    """Solving in place (f may be destroyed, transforms overwrite their input) gives the same numbers
    bit for bit as solving into another array, which leaves f untouched."""
    grid = Grid(N, H, walls)
    rng = np.random.default_rng(3)
    for comp in range(3):
        s = HelmholtzSolver(grid, comp)
        f = rng.standard_normal(N)
        if walls[comp]:
            np.moveaxis(f, comp, 0)[0] = 0.0
        f0 = f.copy()
        out = np.empty_like(f)
        s.solve(f, 0.3, out=out)
        assert np.array_equal(f, f0)
        g = f.copy()
        s.solve(g, 0.3, out=g)
        assert np.array_equal(g, out)
    p = PoissonSolver(grid)
    f = rng.standard_normal(N)
    f -= f.mean()
    f0 = f.copy()
    phi = p.solve(f)
    assert np.array_equal(f, f0)
    p.solve(f, out=f)
    assert np.array_equal(f, phi)


@pytest.mark.parametrize("walls", COMBOS)
def test_poisson_solve_destroying_matches(walls):
    grid = Grid(N, H, walls)
    f = np.random.default_rng(4).standard_normal(N)
    f -= f.mean()
    p = PoissonSolver(grid)
    assert np.array_equal(p.solve_destroying(f.copy()), p.solve(f))
