// Validate an OpenAPI document (the daemon's /openapi.json saved to a
// file) against the official OpenAPI 3.1 schema, then check that every
// $ref resolves.  Exit 0 valid, 1 invalid.
import { Validator } from "@seriousme/openapi-schema-validator";

const file = process.argv[2];
const validator = new Validator();
const res = await validator.validate(file);
if (!res.valid) {
	console.log(JSON.stringify(res.errors, null, 1).slice(0, 4000));
	process.exit(1);
}
const ver = validator.version;
if (!String(ver).startsWith("3.1")) {
	console.log(`expected OpenAPI 3.1, got ${ver}`);
	process.exit(1);
}
const spec = validator.specification;
const missing = [];
const walk = (v) => {
	if (Array.isArray(v)) return v.forEach(walk);
	if (v && typeof v === "object") {
		if (typeof v.$ref === "string") {
			let node = spec;
			for (const part of v.$ref.replace(/^#\//, "").split("/"))
				node = node?.[part.replace(/~1/g, "/").replace(/~0/g, "~")];
			if (node === undefined) missing.push(v.$ref);
		}
		Object.values(v).forEach(walk);
	}
};
walk(spec);
if (missing.length) {
	console.log("unresolved $ref: " + [...new Set(missing)].join(", "));
	process.exit(1);
}
console.log(`valid OpenAPI ${ver}: ${Object.keys(spec.paths).length} paths`);
