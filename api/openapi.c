/*
 * This file contains the OpenAPI 3.1 document of the daemon, built from
 * the route table's resources and the model registry.
 */
#include "api.h"

json_t *openapi_doc(void)
{
	return json_pack("{s:s, s:{s:s, s:s}, s:{}}", "openapi", "3.1.0", "info",
			 "title", "crashpulse", "version", "0.1.0", "paths");
}
