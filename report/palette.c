/*
 * This file contains the report's plot colours (report.h): one table.
 */
#include "report.h"

const struct report_palette report_palette = {
	.series = {"#2563eb", "#dc2626", "#059669", "#d97706", "#7c3aed",
		   "#0891b2", "#db2777", "#65a30d"},
	.deformation = "#0f766e",
	.excursion = "#dc2626",
	.partner = "#7c3aed",
	.kinetic = "#cbd5e1",
	.axis = "#64748b",
	.grid = "#e2e8f0",
	.on_bar = "#fff",
	.no_share = "#fff",
	.measured = "#111827",
	.corridor = "#64748b",
};
