"""Local sets and games built from Python: ConvexSet (Ipopt) with Python constraint functions
against closed-form projections, exceptions from those functions, AffineGame and the expression
game of the general problem against independent formulas, and FileGame from a dict / JSON text
against coevo-gne --json on the same file (to 1e-12)."""
import json
import math
import os

import numpy as np
import pytest

import coevo

TOL = 1e-12


def ball_set(c, r, lower=-10.0, upper=10.0, hess=True):
    """{||y - c|| <= r} as a general convex set g(y) = ||y - c||^2 - r^2 <= 0."""
    c = np.asarray(c, float)
    n = len(c)
    ineq = (lambda y: float((y - c) @ (y - c) - r * r), lambda y: 2.0 * (y - c))
    if hess:
        ineq = ineq + (lambda y: 2.0 * np.eye(n),)
    return coevo.gne.ConvexSet(np.full(n, lower), np.full(n, upper), [ineq])


def ball_projection(z, c, r):  # closed form
    d = z - c
    nd = np.linalg.norm(d)
    return z.copy() if nd <= r else c + r * d / nd


def ipopt_or_skip():
    s = ball_set([0.0, 0.0], 1.0)
    try:
        s.project(np.array([2.0, 0.0]))
    except coevo.BackendUnavailable as e:
        pytest.skip("ConvexSet needs Ipopt: %s" % e)


# ---- ConvexSet

def test_convex_set_projection_is_the_closed_form():
    ipopt_or_skip()
    c, r = np.array([0.5, -1.0, 2.0]), 1.5
    rng = np.random.default_rng(7)
    for hess in (True, False):
        s = ball_set(c, r, hess=hess)
        assert s.dimension == 3 and s.num_inequalities == 1
        for _ in range(5):
            z = c + rng.normal(size=3) * 2.0
            y = s.project(z)
            np.testing.assert_allclose(y, ball_projection(z, c, r), atol=1e-7)
            np.testing.assert_allclose(coevo.gne.project(s, z), y, atol=1e-12)
        assert s.contains(c) and not s.contains(c + 2 * r)
    # a box only (no inequality): the exact clip
    b = coevo.gne.ConvexSet([0.0, 0.0], [1.0, 2.0])
    np.testing.assert_array_equal(b.project(np.array([-1.0, 3.0])), [0.0, 2.0])


def test_convex_set_local_set_gives_the_ball_s_equilibrium():
    ipopt_or_skip()
    # the same two-agent game with each agent's y_i in a disc: exact Ball vs Python ConvexSet
    A = np.array([[0.5, 0.1], [0.1, 0.4]])
    B = np.eye(2)
    games = []
    for make in (lambda: coevo.gne.Ball([0.0, 0.0], 0.5), lambda: ball_set([0.0, 0.0], 0.5)):
        g = coevo.gne.QuadraticGame(A, B)
        for t in (3.0, -2.0):
            g.add_agent(K=0.6 * np.eye(2), Q=1.0, xbar=[t, t], R=np.eye(2), local=make())
        games.append(g)
    s = coevo.gne.Settings(eps_abs=1e-9, max_iter=20000)
    exact, general = (g.solve(x=[1.0, 1.0], settings=s) for g in games)
    assert exact.status == coevo.Status.Solved and general.status == coevo.Status.Solved
    assert np.linalg.norm(exact.y[:2]) == pytest.approx(0.5, abs=1e-9)  # active constraint
    np.testing.assert_allclose(general.y, exact.y, atol=1e-6)


def test_exceptions_from_the_constraint_functions_reach_python():
    ipopt_or_skip()
    def bad_g(y):
        raise ArithmeticError("g failed at %r" % (y,))
    s = coevo.gne.ConvexSet([-5.0], [5.0], [(bad_g, lambda y: np.ones(1))])
    with pytest.raises(ArithmeticError, match="g failed"):
        s.project(np.array([7.0]))
    wrong = coevo.gne.ConvexSet([-5.0, -5.0], [5.0, 5.0], [(lambda y: y @ y - 1, lambda y: np.ones(3))])
    with pytest.raises(ValueError, match="grad"):
        wrong.project(np.array([3.0, 3.0]))
    # inside a GNE solve: the solve stops and raises the same exception
    g = coevo.gne.QuadraticGame(np.eye(1) * 0.5, np.eye(1))
    g.add_agent(K=[[1.0]], Q=1.0, xbar=[4.0], local=s)
    with pytest.raises(ArithmeticError, match="g failed"):
        g.solve(x=[0.0])
    # and nothing is left pending: a good set projects afterwards
    np.testing.assert_allclose(ball_set([0.0], 1.0).project(np.array([3.0])), [1.0], atol=1e-7)
    with pytest.raises(TypeError, match="callable"):
        coevo.gne.ConvexSet([0.0], [1.0], [(1.0, 2.0)])
    with pytest.raises(TypeError, match="tuple"):
        coevo.gne.ConvexSet([0.0], [1.0], ["g"])


# ---- AffineGame

def test_affine_game_solves_the_linear_complementarity_problem():
    # F(y) = M y + q on the box [0, 10]^2 with M positive definite: the VI solution solves
    # y = clip(y - (M y + q)); the unconstrained solution -M^{-1} q lies inside the box
    M = np.array([[2.0, 1.0], [1.0, 2.0]])
    q = np.array([-16.0, -16.0])
    g = coevo.gne.AffineGame(M, q, [1, 1], local=[coevo.gne.Box([0.0], [10.0]), coevo.gne.Box([0.0], [10.0])])
    assert g.num_agents == 2 and g.dimension == 2 and g.state_dimension == 0
    np.testing.assert_array_equal(g.M, M)
    np.testing.assert_allclose(g.pseudo_gradient([1.0, 2.0]), M @ [1.0, 2.0] + q, rtol=0, atol=0)
    # J_1 = 1/2 M_11 y_1^2 + y_1 (M_12 y_2 + q_1)
    assert g.cost(0, [1.0, 2.0]) == pytest.approx(0.5 * 2 + 1 * (1 * 2 - 16), abs=1e-15)
    c = g.constants()
    assert c["eta"] == pytest.approx(1.0, abs=1e-12) and c["ell"] == pytest.approx(3.0, abs=1e-12)
    for method in ("solodov-tseng", "extragradient", "pfb"):
        r = g.solve(method=method, settings=coevo.gne.Settings(eps_abs=1e-12, max_iter=100000))
        assert r.status == coevo.Status.Solved, method
        np.testing.assert_allclose(r.y, np.linalg.solve(M, -q), atol=1e-10)
    # a shared row y_1 + y_2 <= 6 cuts it: by symmetry y = (3, 3)
    g.set_shared_rows(np.array([[1.0, 1.0]]), [6.0])
    r = g.solve(settings=coevo.gne.Settings(eps_abs=1e-12, max_iter=100000))
    np.testing.assert_allclose(r.y, [3.0, 3.0], atol=1e-9)
    assert g.best_response_check(r.y)["max_decrease"] < 1e-9
    with pytest.raises(ValueError, match="q: expected 2 entries"):
        coevo.gne.AffineGame(M, [1.0], [1, 1])


def test_affine_game_equals_an_affine_file_game(shared):
    path = os.path.join(shared, "gnep", "harker1991.json")
    if not os.path.exists(path):
        pytest.skip("%s is absent" % path)
    d = json.load(open(path))
    M, q = np.array(d["F_affine"]["M"]), np.array(d["F_affine"]["q"])
    lo, hi = d["bounds"]["lower"], d["bounds"]["upper"]
    g = coevo.gne.AffineGame(M, q, [1, 1], local=[coevo.gne.Box([lo[k]], [hi[k]]) for k in range(2)])
    g.set_shared_rows(np.array(d["shared_linear"]["A"], float), d["shared_linear"]["b"])
    fg = coevo.gne.read_gnep(path).game
    s = coevo.gne.Settings(eps_abs=1e-10, max_iter=100000)
    a, b = g.solve(settings=s), fg.solve(settings=s)
    assert a.status == b.status == coevo.Status.Solved
    np.testing.assert_allclose(a.y, b.y, atol=1e-8)


# ---- the expression game of the general problem

def problem_with(cost_of):
    A = np.array([[0.5, 0.1], [0.1, 0.4]])
    B = np.array([[1.0], [0.5]])
    agents = [coevo.problem.Agent(Kbar=np.eye(1), xbar=np.full(2, t), Q=1.0, local=coevo.gne.Box([-5.0], [5.0]),
                                  name="a%d" % i, **cost_of(i))
              for i, t in enumerate((1.0, 2.0))]
    return coevo.problem.Problem(A, B, agents), A, B


def test_expression_game_of_a_quadratic_cost_equals_make_game():
    quad, _, _ = problem_with(lambda i: dict(R=[[1.0 + i]], r=[0.25]))
    expr, _, _ = problem_with(lambda i: dict(cost={"f": "0.5*%g*y[0]^2 + 0.25*y[0]" % (1.0 + i),
                                                   "gradient": ["%g*y[0] + 0.25" % (1.0 + i)],
                                                   "mu": 1.0 + i, "L": 1.0 + i}))
    assert expr.has_expression_costs and not quad.has_expression_costs
    gq, ge = coevo.problem.make_game(quad, 0.7), coevo.problem.make_expression_game(expr, 0.7)
    assert ge.is_expression(0) and ge.dimension == 2 and ge.state_dimension == 2
    x = np.array([0.3, -0.2])
    y = np.array([0.4, 1.1])
    np.testing.assert_allclose(ge.pseudo_gradient(y, x), gq.pseudo_gradient(y, x), rtol=1e-14, atol=1e-14)
    for i in range(2):
        assert ge.cost(i, y, x) == pytest.approx(gq.cost(i, y, x), rel=1e-14)
    s = coevo.gne.Settings(eps_abs=1e-12, max_iter=100000)
    a, b = ge.solve(x, settings=s), gq.solve(x, settings=s)
    np.testing.assert_allclose(a.y, b.y, atol=1e-11)
    with pytest.raises(ValueError, match="either R, r"):
        problem_with(lambda i: dict(R=[[1.0]], cost={"f": "y[0]", "gradient": ["1"], "mu": 0, "L": 0}))
    with pytest.raises(ValueError, match="'L' is missing"):
        problem_with(lambda i: dict(cost={"f": "y[0]", "gradient": ["1"], "mu": 0}))


def test_expression_game_solution_is_a_fixed_point_of_the_independent_F():
    # f_i = log(1 + exp(y)) + 0.5 y^2: F = F_track + sigmoid(y) + y, F_track written here with NumPy
    pb, A, B = problem_with(lambda i: dict(cost={"f": "log(1 + exp(y[0])) + 0.5*y[0]^2",
                                                 "gradient": ["1/(1 + exp(-y[0])) + y[0]"],
                                                 "mu": 1.0, "L": 1.25}))
    omega = 0.7
    g = coevo.problem.make_expression_game(pb, omega)
    x = np.array([0.3, -0.2])
    targets = [np.full(2, 1.0), np.full(2, 2.0)]

    def F(y):
        nxt = A @ x + B @ (omega * np.array([[1.0, 1.0]]) @ y)
        track = np.array([(omega * B[:, 0]) @ (nxt - targets[i]) for i in range(2)])
        return track + 1 / (1 + np.exp(-y)) + y
    y = np.array([0.2, -0.7])
    np.testing.assert_allclose(g.pseudo_gradient(y, x), F(y), rtol=1e-13, atol=1e-14)
    r = g.solve(x, settings=coevo.gne.Settings(eps_abs=1e-12, max_iter=100000))
    assert r.status == coevo.Status.Solved
    np.testing.assert_allclose(r.y, np.clip(r.y - F(r.y), -5.0, 5.0), atol=1e-11)
    assert g.constants()["exact"] is False


# ---- FileGame from a dict / JSON text, against coevo-gne

@pytest.mark.parametrize("name", ["harker1991.json", "duopoly_a12.json"])
def test_file_game_from_dict_and_text_matches_coevo_gne(cli, shared, name):
    path = os.path.join(shared, "gnep", name)
    if not os.path.exists(path):
        pytest.skip("%s is absent from the shared GNEP set" % path)
    ref = cli("coevo-gne", path, "--json")
    text = open(path).read()
    s = coevo.gne.Settings(eps_abs=1e-10, max_iter=100000)
    for prob in (coevo.gne.parse_gnep(json.loads(text), source=name), coevo.gne.parse_gnep(text, source=name)):
        assert prob.id == ref["id"]
        r = prob.game.solve("solodov-tseng", s)
        assert r.iterations == ref["iterations"] and r.message == ref["message"]
        np.testing.assert_allclose(r.y, ref["x"], rtol=TOL, atol=TOL)
        assert math.isclose(r.natural_residual, ref["natural_residual"], rel_tol=TOL, abs_tol=TOL)
    with pytest.raises(coevo.ParseError):
        coevo.gne.parse_gnep({"schema": "gnep-anchor/1"}, source="broken")
