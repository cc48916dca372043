/*
 * This file contains the helpers of the study store interface (store.h).
 */
#include <stdlib.h>
#include "store.h"

void store_test_release(struct store_test *t)
{
	free(t->name);
	free(t->format);
	free(t->data);
	t->name = t->format = t->data = NULL;
	t->data_len = 0;
}
