/* One step of the GRU + MLP policy (policies/network.py) in a fixed order of IEEE-754 operations.
 *
 * Built without fast-math and without FMA contraction, so every product and every sum is rounded on its
 * own, in the order written here, on any CPU and with any compiler: each dot product starts from its first
 * term and adds the rest from first to last, as envs.portable_math.matvec does.  tanh and exp are the C
 * library's (pinned by envs.libm), the same functions Python's math module calls.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define MAX_HIDDEN 64
#define PROPRIO 29
#define MAX_OBS 64
#define MLP 64
#define ACTIONS 16
#define NUM_PARAMETERS(H, OBS) (3 * (H) * PROPRIO + 3 * (H) * (H) + MLP * ((H) + (OBS)) + MLP * MLP + ACTIONS * MLP)

static double dot(const double *row, const double *x, int n) {
    double sum = row[0] * x[0];
    for (int j = 1; j < n; j++) {
        double term = row[j] * x[j];
        sum = sum + term;
    }
    return sum;
}

static int get(PyObject *object, Py_buffer *view, Py_ssize_t count, int writable, const char *name) {
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) < 0)
        return -1;
    if (view->itemsize != sizeof(double) || view->format == NULL || strcmp(view->format, "d") != 0 ||
        view->len != count * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "%s must be %zd contiguous float64 values", name, count);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* step(params, x, hidden, action): x (O,) the normalised observation, O its length (43, or 47 with foot
 * contacts; the GRU reads its first 29); hidden (H,) updated in place, its length the GRU's hidden size H
 * (1 to 64); params must fit H and O; action (16,) written. */
static PyObject *step(PyObject *self, PyObject *args) {
    PyObject *p_obj, *x_obj, *h_obj, *a_obj;
    if (!PyArg_ParseTuple(args, "OOOO", &p_obj, &x_obj, &h_obj, &a_obj)) return NULL;
    Py_ssize_t length = PyObject_Length(h_obj);
    if (length < 0) return NULL;
    if (length < 1 || length > MAX_HIDDEN) {
        PyErr_Format(PyExc_ValueError, "hidden must hold 1 to %d values, got %zd", MAX_HIDDEN, length);
        return NULL;
    }
    const int HIDDEN = (int)length;
    Py_ssize_t x_length = PyObject_Length(x_obj);
    if (x_length < 0) return NULL;
    if (x_length < PROPRIO || x_length > MAX_OBS) {
        PyErr_Format(PyExc_ValueError, "x must hold %d to %d values, got %zd", PROPRIO, MAX_OBS, x_length);
        return NULL;
    }
    const int OBS = (int)x_length;
    Py_buffer pv, xv, hv, av;
    if (get(h_obj, &hv, HIDDEN, 1, "hidden") < 0) return NULL;
    if (get(p_obj, &pv, NUM_PARAMETERS(HIDDEN, OBS), 0, "params") < 0) { PyBuffer_Release(&hv); return NULL; }
    if (get(x_obj, &xv, OBS, 0, "x") < 0) { PyBuffer_Release(&pv); PyBuffer_Release(&hv); return NULL; }
    if (get(a_obj, &av, ACTIONS, 1, "action") < 0) {
        PyBuffer_Release(&pv); PyBuffer_Release(&xv); PyBuffer_Release(&hv); return NULL;
    }
    const double *p = pv.buf, *x = xv.buf;
    double *h = hv.buf, *action = av.buf;
    const double *gru_input = p, *gru_hidden = gru_input + 3 * HIDDEN * PROPRIO;
    const double *mlp_0 = gru_hidden + 3 * HIDDEN * HIDDEN, *mlp_1 = mlp_0 + MLP * (HIDDEN + OBS);
    const double *mlp_2 = mlp_1 + MLP * MLP;
    double from_input[3 * MAX_HIDDEN], gates[2 * MAX_HIDDEN], reset_h[MAX_HIDDEN], candidate[MAX_HIDDEN];
    double features[MAX_HIDDEN + MAX_OBS], y0[MLP], y1[MLP];

    for (int i = 0; i < 3 * HIDDEN; i++) from_input[i] = dot(gru_input + i * PROPRIO, x, PROPRIO);
    for (int i = 0; i < 2 * HIDDEN; i++) {
        double z = from_input[i] + dot(gru_hidden + i * HIDDEN, h, HIDDEN);
        gates[i] = 1.0 / (1.0 + exp(-z));
    }
    for (int i = 0; i < HIDDEN; i++) reset_h[i] = gates[HIDDEN + i] * h[i];
    for (int i = 0; i < HIDDEN; i++)
        candidate[i] = tanh(from_input[2 * HIDDEN + i] + dot(gru_hidden + (2 * HIDDEN + i) * HIDDEN, reset_h, HIDDEN));
    for (int i = 0; i < HIDDEN; i++) {
        double keep = (1.0 - gates[i]) * h[i];
        double take = gates[i] * candidate[i];
        h[i] = keep + take;
    }
    for (int i = 0; i < HIDDEN; i++) features[i] = h[i];
    for (int i = 0; i < OBS; i++) features[HIDDEN + i] = x[i];
    for (int i = 0; i < MLP; i++) y0[i] = tanh(dot(mlp_0 + i * (HIDDEN + OBS), features, HIDDEN + OBS));
    for (int i = 0; i < MLP; i++) y1[i] = tanh(dot(mlp_1 + i * MLP, y0, MLP));
    for (int i = 0; i < ACTIONS; i++) action[i] = tanh(dot(mlp_2 + i * MLP, y1, MLP));

    PyBuffer_Release(&pv); PyBuffer_Release(&xv); PyBuffer_Release(&hv); PyBuffer_Release(&av);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"step", step, METH_VARARGS, "step(params, x, hidden, action): one policy step, hidden updated in place"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_forward", "The policy's step in a fixed order.", -1, methods};

PyMODINIT_FUNC PyInit__forward(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL) PyModule_AddIntConstant(m, "MAX_HIDDEN", MAX_HIDDEN);
    if (m != NULL) PyModule_AddIntConstant(m, "MAX_OBS", MAX_OBS);
    return m;
}
