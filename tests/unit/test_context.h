/* cmocka group setup and teardown giving each test an fn_context in *state. */
#ifndef FN_TEST_CONTEXT_H
#define FN_TEST_CONTEXT_H

#include "fn_context.h"

static inline int setup_context(void **state)
{
    *state = fn_context_create();
    return *state ? 0 : -1;
}

static inline int teardown_context(void **state)
{
    fn_context_release(*state);
    return 0;
}

#endif
