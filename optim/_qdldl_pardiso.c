/*
 * IPOPT's PARDISO interface served by QDLDL: an LDL^T factorisation without pivoting on the
 * approximate-minimum-degree ordering (SuiteSparse AMD), from the `qdldl` package (OSQP).
 *
 * IPOPT loads a library of the pardiso-project's calling convention at run time
 * (`linear_solver pardiso`, `pardisolib PATH`): this module is that library. It holds no copy of
 * QDLDL or AMD: `bind(path)` resolves QDLDL_etree, QDLDL_factor, QDLDL_solve and amd_l_order in
 * the `qdldl` package's extension module (64-bit indices), checks them on a 3 x 3 system and
 * keeps them for every solver of the process. IPOPT opens this file by the path it was
 * imported from, so it finds the module that Python loaded, bound.
 *
 * Per KKT structure (phase 11) the pattern is ordered by AMD (twice, see analyse) and the
 * elimination tree is built once; each factorisation (phase 22) fills the permuted upper
 * triangle and factorises it.
 * IPOPT needs the inertia: the count of positive and negative pivots of D (iparm 22, 23). A zero
 * or non-finite pivot is reported as a zero pivot (error -4), a structurally singular pattern
 * (a column of the upper triangle without entries) as error -7: on both IPOPT perturbs the
 * matrix and factorises again.
 *
 * Without pivoting, a pivot can be tiny and its solve inaccurate. Two measures, both measured
 * on the stride NLP's random guesses, keep the solves accurate:
 * - a static regularisation: REGULARISATION is added to the diagonal of the primal rows and
 *   subtracted from that of the constraint rows before the factorisation. The constraint rows
 *   are taken to be the trailing rows that hold only their diagonal in the upper triangle, as
 *   in IPOPT's KKT matrix [W + Sigma, J^T; J, -delta_c I];
 * - REFINEMENT_STEPS steps of iterative refinement of every solve against the matrix IPOPT gave
 *   (not the regularised one), skipped once the residual is below REFINED_ENOUGH of the right
 *   hand side (both in the max norm).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <dlfcn.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define REGULARISATION 1e-9
#define REFINEMENT_STEPS 1
#define REFINED_ENOUGH 1e-14

/* QDLDL's and AMD's types in the `qdldl` package: 64-bit indices, double values. */
typedef long long qd_int;
typedef qd_int (*etree_fn)(qd_int, const qd_int *, const qd_int *, qd_int *, qd_int *, qd_int *);
typedef qd_int (*factor_fn)(qd_int, const qd_int *, const qd_int *, const double *, qd_int *,
                            qd_int *, double *, double *, double *, const qd_int *,
                            const qd_int *, unsigned char *, qd_int *, double *);
typedef void (*solve_fn)(qd_int, const qd_int *, const qd_int *, const double *, const double *,
                         double *);
typedef qd_int (*amd_fn)(qd_int, const qd_int *, const qd_int *, qd_int *, double *, double *);

static etree_fn qd_etree;
static factor_fn qd_factor;
static solve_fn qd_solve;
static amd_fn qd_amd;

/* One KKT structure's ordering, factor and work arrays. */
typedef struct {
  qd_int n, nnz, nprimal;
  qd_int *diagonal;       /* position of each row's diagonal in IPOPT's arrays, -1 if none */
  qd_int *perm;           /* AMD's ordering: row perm[k] of IPOPT's matrix is row k here */
  qd_int *Ap, *Ai, *map;  /* permuted upper triangle (CSC); map: IPOPT's entry -> Ax entry */
  double *Ax;
  qd_int *Lp, *Li, *Lnz, *etree, *iwork;
  double *Lx, *D, *Dinv, *fwork, *work, *rhs, *residual;
  unsigned char *bwork;
} Factor;

static void release(Factor *f) {
  if (!f) return;
  free(f->diagonal); free(f->perm); free(f->Ap); free(f->Ai); free(f->map); free(f->Ax);
  free(f->Lp); free(f->Li); free(f->Lnz); free(f->etree); free(f->iwork);
  free(f->Lx); free(f->D); free(f->Dinv); free(f->fwork); free(f->work); free(f->rhs);
  free(f->residual); free(f->bwork);
  free(f);
}

/* f's upper triangle (CSC, with map) of IPOPT's matrix in the ordering perm (row perm[k] of
   IPOPT's is row k here; inverse: scratch for perm's inverse), its elimination tree and column
   counts of L; returns the factorisation's multiply-adds (the sum of the squared column
   counts), or -1 where a column is empty (structurally singular). */
static double permute(Factor *f, qd_int n, const int *ia, const int *ja, const qd_int *perm,
                      qd_int *inverse) {
  for (qd_int k = 0; k < n; ++k) inverse[perm[k]] = k;
  memset(f->Ap, 0, (n + 1) * sizeof(qd_int));
  for (qd_int i = 0; i < n; ++i)
    for (qd_int k = ia[i] - 1; k < ia[i + 1] - 1; ++k) {
      qd_int a = inverse[i], b = inverse[ja[k] - 1];
      f->Ap[(a > b ? a : b) + 1]++;
    }
  for (qd_int c = 0; c < n; ++c) f->Ap[c + 1] += f->Ap[c];
  qd_int *next = f->iwork;  /* next free slot per column (iwork holds 3 n) */
  memcpy(next, f->Ap, n * sizeof(qd_int));
  for (qd_int i = 0; i < n; ++i)
    for (qd_int k = ia[i] - 1; k < ia[i + 1] - 1; ++k) {
      qd_int a = inverse[i], b = inverse[ja[k] - 1];
      qd_int slot = next[a > b ? a : b]++;
      f->Ai[slot] = a > b ? b : a;
      f->map[k] = slot;
    }
  if (qd_etree(n, f->Ap, f->Ai, f->iwork, f->Lnz, f->etree) < 0) return -1;
  double flops = 0.0;
  for (qd_int k = 0; k < n; ++k) flops += (double)f->Lnz[k] * (double)f->Lnz[k];
  return flops;
}

/* The ordering and the pattern of L of IPOPT's upper-triangular CSR (1-based) pattern; 0, -1
   where memory runs out, -7 where a row has no entry on or right of the diagonal.
   AMD breaks its ties by the order of the rows it is given, so AMD applied once more to its own
   ordering gives another; of the two, the one whose factorisation takes fewer multiply-adds is
   kept (measured on the stride NLP's matrices: the second has 39 % fewer in the first stage,
   where it halves the time per factorisation, 20 % fewer in the second, 5-6 % more in the
   third and fourth). */
static int analyse(Factor *f, qd_int n, const int *ia, const int *ja) {
  qd_int nnz = ia[n] - 1;
  f->n = n; f->nnz = nnz; f->nprimal = n;
  for (qd_int i = n - 1; i >= 0; --i) {
    if (ia[i + 1] - ia[i] == 1 && ja[ia[i] - 1] - 1 == i) f->nprimal = i; else break;
  }
  f->diagonal = malloc(n * sizeof(qd_int)); f->perm = malloc(n * sizeof(qd_int));
  f->Ap = malloc((n + 1) * sizeof(qd_int)); f->Ai = malloc((nnz + 1) * sizeof(qd_int));
  f->map = malloc((nnz + 1) * sizeof(qd_int)); f->Ax = malloc((nnz + 1) * sizeof(double));
  f->Lnz = malloc(n * sizeof(qd_int)); f->etree = malloc(n * sizeof(qd_int));
  f->iwork = malloc(3 * n * sizeof(qd_int));
  qd_int *inverse = malloc(n * sizeof(qd_int)), *again = malloc(n * sizeof(qd_int));
  if (!f->diagonal || !f->perm || !f->Ap || !f->Ai || !f->map || !f->Ax || !f->Lnz ||
      !f->etree || !f->iwork || !inverse || !again) {
    free(inverse); free(again); return -1;
  }
  for (qd_int i = 0; i < n; ++i) {
    f->diagonal[i] = -1;
    for (qd_int k = ia[i] - 1; k < ia[i + 1] - 1; ++k) if (ja[k] - 1 == i) f->diagonal[i] = k;
  }
  for (qd_int i = 0; i <= n; ++i) f->Ap[i] = ia[i] - 1;  /* IPOPT's pattern, 0-based */
  for (qd_int k = 0; k < nnz; ++k) f->Ai[k] = ja[k] - 1;
  if (qd_amd(n, f->Ap, f->Ai, f->perm, NULL, NULL) < 0) {  /* AMD_OK 0, AMD_OK_BUT_JUMBLED 1 */
    free(inverse); free(again); return -1;
  }
  double flops = permute(f, n, ia, ja, f->perm, inverse);
  if (flops >= 0 && qd_amd(n, f->Ap, f->Ai, again, NULL, NULL) >= 0) {
    for (qd_int k = 0; k < n; ++k) again[k] = f->perm[again[k]];  /* in IPOPT's rows */
    if (permute(f, n, ia, ja, again, inverse) < flops) memcpy(f->perm, again, n * sizeof(qd_int));
    else permute(f, n, ia, ja, f->perm, inverse);
  }
  free(inverse); free(again);
  if (flops < 0) return -7;
  qd_int lnz = 0;
  for (qd_int k = 0; k < n; ++k) lnz += f->Lnz[k];
  f->Lp = malloc((n + 1) * sizeof(qd_int)); f->Li = malloc((lnz + 1) * sizeof(qd_int));
  f->Lx = malloc((lnz + 1) * sizeof(double));
  f->D = malloc(n * sizeof(double)); f->Dinv = malloc(n * sizeof(double));
  f->fwork = malloc(n * sizeof(double)); f->work = malloc(n * sizeof(double));
  f->rhs = malloc(n * sizeof(double)); f->residual = malloc(n * sizeof(double));
  f->bwork = malloc(n);
  if (!f->Lp || !f->Li || !f->Lx || !f->D || !f->Dinv || !f->fwork || !f->work || !f->rhs ||
      !f->residual || !f->bwork)
    return -1;
  return 0;
}

/* Factorise the regularised matrix; the count of positive pivots, or -1 for a zero pivot. */
static qd_int factorise(Factor *f, const double *a) {
  for (qd_int k = 0; k < f->nnz; ++k) f->Ax[f->map[k]] = a[k];
  for (qd_int i = 0; i < f->n; ++i)
    if (f->diagonal[i] >= 0)
      f->Ax[f->map[f->diagonal[i]]] += i < f->nprimal ? REGULARISATION : -REGULARISATION;
  qd_int positive = qd_factor(f->n, f->Ap, f->Ai, f->Ax, f->Lp, f->Li, f->Lx, f->D, f->Dinv,
                              f->Lnz, f->etree, f->bwork, f->iwork, f->fwork);
  if (positive < 0) return -1;
  for (qd_int i = 0; i < f->n; ++i)
    if (!isfinite(f->D[i]) || f->D[i] == 0.0) return -1;
  return positive;
}

/* x += K^-1 r through the factor, K in IPOPT's ordering. */
static void solve_add(Factor *f, const double *r, double *x) {
  for (qd_int k = 0; k < f->n; ++k) f->work[k] = r[f->perm[k]];
  qd_solve(f->n, f->Lp, f->Li, f->Lx, f->Dinv, f->work);
  for (qd_int k = 0; k < f->n; ++k) x[f->perm[k]] += f->work[k];
}

/* r = b - K x for IPOPT's symmetric K (upper CSR, 1-based); its max norm over b's. */
static double residual(const Factor *f, const double *a, const int *ia, const int *ja,
                       const double *b, const double *x, double *r) {
  memcpy(r, b, f->n * sizeof(double));
  for (qd_int i = 0; i < f->n; ++i)
    for (qd_int k = ia[i] - 1; k < ia[i + 1] - 1; ++k) {
      qd_int j = ja[k] - 1;
      r[i] -= a[k] * x[j];
      if (j != i) r[j] -= a[k] * x[i];
    }
  double rn = 0.0, bn = 0.0;
  for (qd_int i = 0; i < f->n; ++i) { rn = fmax(rn, fabs(r[i])); bn = fmax(bn, fabs(b[i])); }
  return bn > 0.0 ? rn / bn : rn;
}

/* x = K^-1 b, refined; b is overwritten with x. Returns the refinement steps taken. */
static int solve(Factor *f, const double *a, const int *ia, const int *ja, double *b,
                 double *x) {
  memcpy(f->rhs, b, f->n * sizeof(double));
  memset(x, 0, f->n * sizeof(double));
  solve_add(f, f->rhs, x);
  int step = 0;
  for (; step < REFINEMENT_STEPS; ++step) {
    if (residual(f, a, ia, ja, f->rhs, x, f->residual) < REFINED_ENOUGH) break;
    solve_add(f, f->residual, x);
  }
  memcpy(b, x, f->n * sizeof(double));  /* IPOPT reads the solution from b */
  return step;
}

/* -- the pardiso-project interface (the subset IPOPT calls) ------------------------------- */
void pardiso_ipopt_newinterface(void) {}

void pardisoinit(void *pt, const int *mtype, const int *solver, int *iparm, double *dparm,
                 int *error) {
  (void)mtype; (void)solver; (void)dparm;
  memset(pt, 0, 64 * sizeof(void *));
  memset(iparm, 0, 64 * sizeof(int));
  *error = qd_factor ? 0 : -10;  /* -10: no licence, the nearest of PARDISO's codes */
}

void pardiso(void **pt, const int *maxfct, const int *mnum, const int *mtype, const int *phase,
             const int *n, const double *a, const int *ia, const int *ja, int *perm,
             const int *nrhs, int *iparm, const int *msglvl, double *b, double *x, int *error,
             double *dparm) {
  (void)maxfct; (void)mnum; (void)mtype; (void)perm; (void)msglvl; (void)dparm;
  Factor *f = (Factor *)pt[0];
  *error = 0;
  if (*phase <= 0) { release(f); pt[0] = NULL; return; }
  int first = *phase / 10, last = *phase % 10;
  if (first == 1) {
    release(f);
    f = calloc(1, sizeof(Factor));
    pt[0] = f;
    int analysed = f ? analyse(f, *n, ia, ja) : -1;
    if (analysed) { *error = analysed == -7 ? -7 : -2; return; }  /* -2: not enough memory */
  }
  if (!f) { *error = -1; return; }  /* -1: input inconsistent */
  if (first <= 2 && last >= 2) {
    qd_int positive = factorise(f, a);
    if (positive < 0) { *error = -4; return; }  /* -4: zero pivot */
    iparm[21] = (int)positive;
    iparm[22] = (int)(f->n - positive);
    iparm[13] = 0;  /* perturbed pivots */
  }
  if (last == 3) {
    int steps = 0;  /* iparm 7: the most refinement steps any right-hand side took */
    for (int r = 0; r < *nrhs; ++r) {
      int taken = solve(f, a, ia, ja, b + (long)r * f->n, x + (long)r * f->n);
      if (taken > steps) steps = taken;
    }
    iparm[6] = steps;
  }
}

/* -- the Python module ----------------------------------------------------------------------- */
/* QDLDL and AMD on [[4, 1, 0], [1, -3, 2], [0, 2, 5]]: one negative pivot, x of K x = (1, 2, 3). */
static const char *self_check(void) {
  qd_int Ap[] = {0, 1, 3, 5}, Ai[] = {0, 0, 1, 1, 2};
  double Ax[] = {4.0, 1.0, -3.0, 2.0, 5.0}, x[] = {0.0, 0.0, 0.0};
  qd_int perm[3], Lnz[3], etree[3], iwork[9], Lp[4], Li[3];
  double Lx[3], D[3], Dinv[3], fwork[3];
  unsigned char bwork[3];
  if (qd_amd(3, Ap, Ai, perm, NULL, NULL) < 0) return "amd_l_order failed";
  qd_int lnz = qd_etree(3, Ap, Ai, iwork, Lnz, etree);
  if (lnz != 2) return "QDLDL_etree gave another pattern";
  if (qd_factor(3, Ap, Ai, Ax, Lp, Li, Lx, D, Dinv, Lnz, etree, bwork, iwork, fwork) != 2)
    return "QDLDL_factor gave another inertia";
  const double b[] = {4.0 + 2.0, 1.0 - 6.0 + 6.0, 4.0 + 15.0}, want[] = {1.0, 2.0, 3.0};
  memcpy(x, b, sizeof x);
  qd_solve(3, Lp, Li, Lx, Dinv, x);
  for (int i = 0; i < 3; ++i)
    if (fabs(x[i] - want[i]) > 1e-12) return "QDLDL_solve gave another solution";
  return NULL;
}

static PyObject *bind(PyObject *self, PyObject *arg) {
  (void)self;
  PyObject *encoded;
  if (!PyUnicode_FSConverter(arg, &encoded)) return NULL;
  void *library = dlopen(PyBytes_AS_STRING(encoded), RTLD_NOW | RTLD_LOCAL);
  Py_DECREF(encoded);
  if (!library) return PyErr_Format(PyExc_ImportError, "cannot open qdldl: %s", dlerror());
  etree_fn etree = (etree_fn)dlsym(library, "QDLDL_etree");
  factor_fn factor = (factor_fn)dlsym(library, "QDLDL_factor");
  solve_fn solve_ = (solve_fn)dlsym(library, "QDLDL_solve");
  amd_fn amd = (amd_fn)dlsym(library, "amd_l_order");
  if (!etree || !factor || !solve_ || !amd) {
    dlclose(library);
    return PyErr_Format(PyExc_ImportError,
                        "the qdldl library lacks QDLDL_etree, QDLDL_factor, QDLDL_solve or "
                        "amd_l_order");
  }
  etree_fn old_etree = qd_etree; factor_fn old_factor = qd_factor;
  solve_fn old_solve = qd_solve; amd_fn old_amd = qd_amd;
  qd_etree = etree; qd_factor = factor; qd_solve = solve_; qd_amd = amd;
  const char *failed = self_check();
  if (failed) {  /* keep the binding there was */
    qd_etree = old_etree; qd_factor = old_factor; qd_solve = old_solve; qd_amd = old_amd;
    dlclose(library);
    return PyErr_Format(PyExc_ImportError, "the qdldl library fails a 3 x 3 check: %s", failed);
  }
  Py_RETURN_NONE;
}

static PyObject *bound(PyObject *self, PyObject *unused) {
  (void)self; (void)unused;
  return PyBool_FromLong(qd_factor != NULL);
}

static PyMethodDef methods[] = {
    {"bind", bind, METH_O,
     "bind(path): use QDLDL and AMD from the shared library at path (the qdldl package's "
     "extension module); ImportError if it lacks them or fails a 3 x 3 check, the binding "
     "made before (if any) kept."},
    {"bound", bound, METH_NOARGS, "bound(): whether bind succeeded in this process."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_qdldl_pardiso",
    "IPOPT's PARDISO interface served by QDLDL (see the C source's header).", -1, methods,
};

PyMODINIT_FUNC PyInit__qdldl_pardiso(void) { return PyModule_Create(&module); }
