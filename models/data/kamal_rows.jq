# Print the vehicle rows of models/kamal.c (KAMAL_VEHICLE_ROWS) from a
# vehicle file, so the compiled defaults follow models/data/kamal.json:
#   jq -r -f models/data/kamal_rows.jq models/data/kamal.json
# (tests/test_kamal_data.c fails until the two agree value for value).
def num: tostring;
def pad6(a): (a + [0,0,0,0,0,0])[0:6];
def law(nm; c):
  "\tLAW(\"" + nm + "\", " + (c.deflection_m | length | tostring) + ", "
  + (pad6(c.deflection_m) | map(num) | join(", ")) + ",\t\\\n\t    "
  + (pad6(c.force_N) | map(num) | join(", ")) + "),\t\\";
"\t{\"m1\", \"kg\", \"body mass\", " + (.masses_kg.body|num) + ", 100, 10000, 3},\t\\",
"\t{\"m2\", \"kg\", \"engine mass\", " + (.masses_kg.engine|num) + ", 10, 3000, 3},\t\\",
"\t{\"m3\", \"kg\", \"cross-member/suspension mass\", " + (.masses_kg.cross_member|num) + ", 5, 2000, 3},\t\\",
"\t{\"dlf_pct_per_kmh\", \"%/(km/h)\", \"dynamic load factor K: loading \"\t\\",
"\t \"force x (1 + K x crush rate)\", " + (.dynamic_load_factor_pct_per_kmh|num) + ", 0, 5, 0},\t\\",
(.members | to_entries[] | "\tMEMBER(\"" + .key + "\", " + (.value.clearance_m|num) + ", " + (.value.unloading_slope_N_per_m|num) + ", " + ((.value.scale // 1)|num) + "),\t\\"),
(.members | to_entries[] | law(.key; .value.load_curve)),
(.members | to_entries[] | select(.value.rearward_curve) | law(.key + "r"; .value.rearward_curve))
