/* What the slim plant FMU needs of the process that loads it, said loudly when it is missing:
 * on the host's logger (Fatal) and on standard error (a host may show neither its logger's
 * messages at instantiation nor a failed instantiation: ecos ran on with the plant's
 * variables 0.0). Included by shim2.c and shim3.c. */
#ifndef SLIM_NEEDS_H
#define SLIM_NEEDS_H

#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#define SLIM_PYTHON "3.11"
#define SLIM_NEEDS \
    "The slim plant FMU runs on the Python of the process that loads it: Python " SLIM_PYTHON \
    " (its libpython loaded or preloaded) with the packages of resources/requirements.txt " \
    "(exudyn, numpy, pythonfmu); a host that is no such Python needs LD_PRELOAD=<libpython" \
    SLIM_PYTHON ".so.1.0> PYTHONHOME=<its prefix> PYTHONPATH=<its site-packages> " \
    "(fmus/plant/README.md), or take the self-contained Plant_standalone.fmu, which carries " \
    "its Python (cosim export without --slim)"

/* What failed when pythonfmu (or pythonfmu3: tool) instantiated nothing. */
#define SLIM_IMPORT_FAILED(tool) \
    tool " could not instantiate the plant (an import in the host's Python failed: a " \
    "package missing or of another version)"

/* The version of the Python running in this process, or NULL if there is none. */
static const char *slim_python(void)
{
    const char *(*version)(void);
    *(void **)&version = dlsym(RTLD_DEFAULT, "Py_GetVersion");
    return version ? version() : NULL;
}

/* NULL if this process has a Python the slim FMU can run on, else why not (in buf). */
static const char *slim_unusable(char *buf, size_t n)
{
    const char *v = slim_python();
    if (!v) {
        snprintf(buf, n, "this process has no Python (no libpython is loaded)");
        return buf;
    }
    if (strncmp(v, SLIM_PYTHON, strlen(SLIM_PYTHON)) != 0 ||
        (v[strlen(SLIM_PYTHON)] >= '0' && v[strlen(SLIM_PYTHON)] <= '9')) {
        snprintf(buf, n, "this process runs Python %.*s, not %s", (int)strcspn(v, " "), v,
                 SLIM_PYTHON);
        return buf;
    }
    return NULL;
}

/* The whole message (what failed, then what is needed) in buf, also on stderr. */
static const char *slim_say(char *buf, size_t n, const char *what)
{
    snprintf(buf, n, "Plant FMU (slim): %s. %s", what, SLIM_NEEDS);
    fprintf(stderr, "%s\n", buf);
    fflush(stderr);
    return buf;
}

#endif
