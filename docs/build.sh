#!/bin/sh
# The API documentation, complete from a cold start:
#
#   sh docs/build.sh            # then open target/doc/amb/index.html
#
# 1. Each crate is documented after the crates it links to. A cold
#    `cargo doc --workspace` documents the crates in parallel, and rustdoc
#    renders a link into a crate whose documentation does not exist yet as
#    plain text, without a warning; in this order every link resolves.
# 2. The math renders offline: docs/katex-header.html loads the KaTeX copy
#    in docs/katex, which is put at the root of the documentation here
#    (without it, the header falls back to the CDN).
# Extra arguments go to every `cargo doc` (e.g. --locked, --open).
set -eu
cd "$(dirname "$0")/.."
root=$PWD
RUSTDOCFLAGS="${RUSTDOCFLAGS:-} --html-in-header $root/docs/katex-header.html"
export RUSTDOCFLAGS
# dependency order; the features are those the workspace builds with
for crate in amb-core amb-embedded amb-plants:serde amb-estimators:serde amb-study:serde,rayon \
  amb-mpc:serde amb-rotor:serde amb-analysis:serde amb-ident:serde amb amb-figure amb-rt:serde amb-rig; do
  name=${crate%%:*}
  if [ "$name" = "$crate" ]; then
    cargo doc -p "$name" --no-deps "$@"
  else
    cargo doc -p "$name" --no-deps --features "${crate#*:}" "$@"
  fi
done
doc="${CARGO_TARGET_DIR:-target}/doc"
rm -rf "$doc/katex"
cp -R docs/katex "$doc/katex"
echo "documentation: $doc/amb/index.html (KaTeX from $doc/katex)"
