#!/usr/bin/env bash
# Print the Debian mirror this machine's apt uses for bookworm (read from
# /etc/apt/sources.list.d/*.sources and /etc/apt/sources.list at run time,
# so no mirror is written into the repository).  Exit 1 if none.
set -u
for f in /etc/apt/sources.list.d/*.sources; do
	[ -f "$f" ] || continue
	# deb822: blank-line separated stanzas; take the first "deb" stanza
	# whose Suites has plain "bookworm".
	uri=$(awk 'BEGIN { RS = ""; FS = "\n" }
		{
			types = suites = uris = ""
			for (i = 1; i <= NF; i++) {
				if ($i ~ /^Types:/) types = $i
				if ($i ~ /^Suites:/) suites = $i
				if ($i ~ /^URIs:/) uris = $i
			}
			if (types ~ /(^|[ \t])deb([ \t]|$)/ && suites ~ /[ \t]bookworm([ \t]|$)/) {
				sub(/^URIs:[ \t]*/, "", uris); split(uris, u, /[ \t]+/)
				print u[1]; exit
			}
		}' "$f")
	if [ -n "$uri" ]; then echo "$uri"; exit 0; fi
done
if [ -f /etc/apt/sources.list ]; then
	uri=$(awk '$1 == "deb" {
			i = 2; if ($2 ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
			if ($(i + 1) == "bookworm") { print $i; exit }
		}' /etc/apt/sources.list)
	if [ -n "$uri" ]; then echo "$uri"; exit 0; fi
fi
exit 1
