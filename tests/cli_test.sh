#!/usr/bin/env bash
# CLI behaviour tests: round trips checked by the independent ../shared/tools scripts, error
# messages and exit codes, no partial output on failure, --force, info --json, export-thesis.
# Usage: cli_test.sh QUADZIP TOOLS_DIR SOURCE_DIR
set -u
QZ=$1; TOOLS=$2; SRC=$3
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
pass=0; fail=0
check() {  # check NAME COMMAND...: passes when COMMAND exits 0
  local name=$1; shift
  if "$@" >"$W/last.out" 2>&1; then pass=$((pass+1)); else fail=$((fail+1)); echo "FAIL: $name"; sed 's/^/    /' "$W/last.out" | head -20; fi
}
expect_exit() {  # expect_exit CODE PATTERN COMMAND...: exit code CODE and stderr matching PATTERN
  local code=$1 pat=$2; shift 2
  "$@" >"$W/o" 2>"$W/e"; local rc=$?
  [ "$rc" = "$code" ] && grep -qE -- "$pat" "$W/e"
}

# Round trips of generated meshes, checked by mesh_compare.py (independent of our renumbering).
gen() { python3 "$TOOLS/gen_quads.py" "$@" 2>/dev/null; }
gen cube 6 -o "$W/cube.obj"; gen sphere 5 -o "$W/sphere.obj"; gen torus 20 12 -o "$W/torus.obj"
gen genus2 8 5 2 -o "$W/genus2.obj"; gen voxgenus 12 8 2 4 -o "$W/vox4.obj"
gen holes 16 12 5 -o "$W/holes.obj"; gen twocomp 4 -o "$W/twocomp.obj"; gen plane 9 7 -o "$W/plane.obj"
gen irrtorus 40 30 --jitter 0.2 --shuffle -o "$W/irr.obj"
for m in cube sphere torus genus2 vox4 holes twocomp plane irr; do
  check "verify $m" "$QZ" -q verify "$W/$m.obj"
  check "compress $m" "$QZ" -q compress "$W/$m.obj" -o "$W/$m.qz"
  check "decompress $m" "$QZ" -q decompress "$W/$m.qz" -o "$W/$m.back.obj"
  check "mesh_compare $m" python3 "$TOOLS/mesh_compare.py" "$W/$m.obj" "$W/$m.back.obj" --all-vertices
done
cp "$SRC/examples/fandisk_quads.obj" "$W/ex.obj"
check "example verify prints bpv" bash -c "'$QZ' verify '$W/ex.obj' | grep -q 'bits/vertex'"

# Default output names, refusal to overwrite, --force.
check "default output name" bash -c "'$QZ' -q compress '$W/ex.obj' && test -s '$W/ex.qz'"
check "refuses to overwrite" expect_exit 1 "exists; use --force" "$QZ" compress "$W/ex.obj" -o "$W/ex.qz"
check "--force overwrites" "$QZ" -q compress "$W/ex.obj" -o "$W/ex.qz" --force

# Errors: one line naming file and problem, exit 1; nothing left behind.
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 3 4\n' > "$W/tri.obj"
check "bad orientation named with line (--strict)" expect_exit 1 "^quadzip: error: .*tri.obj:6: edge \(3, 4\) is traversed in the same direction by faces 1 and 2" "$QZ" compress --strict "$W/tri.obj" -o "$W/tri.qz"
# By default messy input is coded exactly (format 13: manifold pieces plus a repair section, or its
# faces as they are where that is smaller, as for these two faces), with the problem named in a warning.
check "messy input coded exactly" expect_exit 0 "tri.obj: not a clean manifold \(edge \(3, 4\) is traversed in the same direction.*coded exactly as its faces as they are" "$QZ" compress "$W/tri.obj" -o "$W/tri5.qz"
check "messy decompress" "$QZ" -q decompress "$W/tri5.qz" -o "$W/tri5.obj"
check "messy mesh_compare" python3 "$TOOLS/mesh_compare.py" "$W/tri.obj" "$W/tri5.obj" --all-vertices
check "messy info format 13, face list" bash -c "'$QZ' info '$W/tri5.qz' | grep -q 'format 13.0' && '$QZ' info '$W/tri5.qz' | grep -q 'messy input coded as its faces' && '$QZ' info --json '$W/tri5.qz' | grep -q '\"connectivity_coding\": \"face list\"'"
# A vertex per face (flat shading): coded welded, named by info, back exactly (the independent comparer).
check "split vertices coded welded" bash -c "'$QZ' -q compress -f '$SRC/tests/golden/v13/split_genus2.obj' -o '$W/split.qz' && '$QZ' info '$W/split.qz' | grep -q 'coded welded: 250 vertices' && '$QZ' info --json '$W/split.qz' | grep -q '\"split_copies\": 250' && '$QZ' -q decompress -f '$W/split.qz' -o '$W/split.obj' && python3 '$TOOLS/mesh_compare.py' '$SRC/tests/golden/v13/split_genus2.obj' '$W/split.obj' --all-vertices"
check "messy teapot: manifold pieces, repaired" bash -c "'$QZ' -q compress -f '$TOOLS/../corpus/alec_teapot.obj' -o '$W/teapot.qz' && '$QZ' info '$W/teapot.qz' | grep -q 'messy input restored by' && ! '$QZ' info --json '$W/teapot.qz' | grep -q connectivity_coding"
check "messy --format thesis is refused by name" expect_exit 1 "format 1 takes clean manifolds only" "$QZ" compress --format thesis "$W/tri.obj" -o "$W/tri1.qz"
for m in osd_catmark_nonman_edge100 osd_catmark_nonman_quadpole360 igl_truck alec_teapot draco_non_manifold_wrap; do
  check "messy corpus $m" bash -c "'$QZ' -q compress '$TOOLS/../corpus/$m.obj' -o '$W/$m.qz' 2>/dev/null && '$QZ' -q decompress '$W/$m.qz' -o '$W/$m.back.obj' && python3 '$TOOLS/mesh_compare.py' '$TOOLS/../corpus/$m.obj' '$W/$m.back.obj' --all-vertices"
done
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n' > "$W/tet.obj"
check "triangles compress by default" "$QZ" -q verify "$W/tet.obj"
check "format 1 refuses triangles by name" expect_exit 1 "tet.obj:5: face 1 has 3 corners; format 1 codes quads only" "$QZ" compress --format 1 "$W/tet.obj" -o "$W/tet1.qz"
check "no output after failure" bash -c "! ls '$W' | grep -qE '^(tri|tet1).qz'"
printf 'v 0 0 0\nv 1 0 x\n' > "$W/bad.obj"
check "parse error names line" expect_exit 1 "bad.obj:2: bad vertex coordinate" "$QZ" info "$W/bad.obj"
head -c 100 "$W/cube.qz" > "$W/trunc.qz"
check "truncated stream" expect_exit 1 "trunc.qz: file truncated" "$QZ" decompress "$W/trunc.qz" -o "$W/trunc.obj"
check "no output after decode failure" bash -c "! ls '$W' | grep -q '^trunc.obj'"
python3 -c "import sys; d = bytearray(open(sys.argv[1], 'rb').read()); d[40] ^= 0x55; open(sys.argv[2], 'wb').write(d)" "$W/cube.qz" "$W/flip.qz"
check "corrupted stream" expect_exit 1 "checksum mismatch" "$QZ" decompress "$W/flip.qz" -o "$W/flip.obj"
check "usage error exits 2" expect_exit 2 "error" "$QZ" compress
check "missing file" expect_exit 2 "error" "$QZ" verify "$W/nope.obj"
# Texture coordinates and normals per corner, seams included, checked by attr_compare.py.
for m in vcl_spot_quadrangulated alec_beast osd_catmark_lefthanded osd_catmark_nonquads alec_suzanne; do
  check "attributes round trip ($m)" bash -c "'$QZ' -q compress '$TOOLS/../corpus/$m.obj' -o '$W/$m.qz' && '$QZ' -q decompress '$W/$m.qz' -o '$W/$m.back.obj' && python3 '$TOOLS/attr_compare.py' '$TOOLS/../corpus/$m.obj' '$W/$m.back.obj' | grep -q '^equal'"
done
check "quantized attributes verify" bash -c "'$QZ' verify -q 14 --quantize-uv 12 --quantize-normal 10 '$TOOLS/../corpus/osd_catmark_lefthanded.obj' 2>/dev/null | grep -q 'texture coordinates at 12 bits'"
check "attribute bytes reported" bash -c "'$QZ' verify '$TOOLS/../corpus/alec_suzanne.obj' 2>/dev/null | grep -q 'corner attributes'"
check "info --json attributes" bash -c "'$QZ' info --json '$W/alec_beast.qz' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"format_version\"]==\"13.2\" and d[\"texcoords\"]>0 and d[\"bytes_attributes\"]>0, d; assert d[\"bytes_total\"]==d[\"bytes_container\"]+d[\"bytes_connectivity\"]+d[\"bytes_geometry\"]+d[\"bytes_attributes\"], d'"

# OBJ metadata: mtllib lines and each face's object/group/material/smoothing group come back
# (counted per tag by an independent reader), with no "ignored" warning.
tag_counts() {
  python3 - "$1" <<'PY'
import sys, collections
cur = {'o': '', 'g': '', 'usemtl': '', 's': ''}; libs = []; n = collections.Counter()
for line in open(sys.argv[1]):
    k = line.split()[:1]
    if not k: continue
    k = k[0]; rest = line.strip()[len(k):].strip()
    if k in cur: cur[k] = 'off' if (k == 's' and rest == '0') else rest
    elif k == 'mtllib': libs.append(rest)
    elif k == 'f': n[tuple(cur.values())] += 1
print(libs, sorted(n.items()))
PY
}
for m in vcl_spot_quadrangulated osd_catmark_lefthanded bncc_canyon; do
  check "metadata compress ($m)" bash -c "'$QZ' compress '$TOOLS/../corpus/$m.obj' -o '$W/$m.meta.qz' 2>'$W/$m.warn' && ! grep -q 'ignored' '$W/$m.warn'"
  check "metadata decompress ($m)" "$QZ" -q decompress "$W/$m.meta.qz" -o "$W/$m.meta.obj"
  tag_counts "$TOOLS/../corpus/$m.obj" > "$W/$m.tags.in"; tag_counts "$W/$m.meta.obj" > "$W/$m.tags.out" 2>&1
  check "metadata per face ($m)" cmp "$W/$m.tags.in" "$W/$m.tags.out"
done
check "info shows metadata" bash -c "'$QZ' info '$W/osd_catmark_lefthanded.meta.qz' | grep -q 'OBJ metadata: .*(33 object/group/material tags'"

# info, --json, export-thesis.
# info agrees with the independent mesh_stats.py on every generated and a few corpus meshes.
info_matches() {
  python3 - "$QZ" "$TOOLS" "$1" <<'PY'
import json, subprocess, sys
qz, tools, path = sys.argv[1:]
ours = json.loads(subprocess.run([qz, "info", "--json", path], capture_output=True, text=True, check=True).stdout)
ref = json.loads(subprocess.run([sys.executable, tools + "/mesh_stats.py", "--json", path], capture_output=True, text=True, check=True).stdout)
pairs = [("vertices", "vertices"), ("faces", "faces"), ("edges", "edges"), ("components", "components"),
         ("boundary_loops", "boundary_loops"), ("euler_characteristic", "euler_characteristic"),
         ("non_manifold_edges", "non_manifold_edges"), ("non_manifold_vertices", "non_manifold_vertices"),
         ("degenerate_faces", "degenerate_faces"), ("inconsistent_edges", "inconsistently_oriented_edges")]
bad = [(a, ours[a], ref[b]) for a, b in pairs if ours[a] != ref[b]]
if ref["genus_estimate"].lstrip("-").replace(".", "").isdigit() and float(ref["genus_estimate"]) != ours["genus"]:
    bad.append(("genus", ours["genus"], ref["genus_estimate"]))
assert not bad, bad
PY
}
for m in cube sphere torus genus2 vox4 holes twocomp plane irr; do check "info = mesh_stats ($m)" info_matches "$W/$m.obj"; done
for m in osd_catmark_nonman_edges alec_teapot igl_truck draco_test_nm osd_catmark_val2_foldover; do
  check "info = mesh_stats ($m)" info_matches "$TOOLS/../corpus/$m.obj"
done
check "info text" bash -c "'$QZ' info '$W/holes.obj' | grep -q 'boundary loops 6'"
check "info --json keys" bash -c "'$QZ' info --json '$W/ex.qz' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert all(k in d for k in (\"format_version\",\"vertices\",\"faces\",\"bytes_total\",\"bytes_connectivity\",\"bytes_geometry\")), d; assert d[\"bytes_total\"]==d[\"bytes_container\"]+d[\"bytes_connectivity\"]+d[\"bytes_geometry\"]'"
gen cube 1 -o "$W/c1.obj"
check "export-thesis cube codes" bash -c "'$QZ' -q export-thesis '$W/c1.obj' '$W/th' && test \"\$(cat '$W/th/codes')\" = 'Q13 Q12 Q12 Q6 Q1' && test \$(wc -l < '$W/th/vertices') = 8 && test ! -s '$W/th/handles'"
check "compress --format 1" bash -c "'$QZ' -q compress --format 1 '$W/torus.obj' -o '$W/t1.qz' && '$QZ' info --json '$W/t1.qz' | grep -q '\"format_version\": \"1.0\"' && '$QZ' -q decompress '$W/t1.qz' -o '$W/t1.obj' && python3 '$TOOLS/mesh_compare.py' '$W/torus.obj' '$W/t1.obj' --all-vertices"
# The CLI re-executes itself once with glibc's huge-page tunable; both ways out of it work.
check "huge pages off" bash -c "QUADZIP_NO_HUGE_PAGES=1 '$QZ' -q compress -f '$W/torus.obj' -o '$W/thp0.qz' && QUADZIP_NO_HUGE_PAGES=1 '$QZ' -q decompress -f '$W/thp0.qz' -o '$W/thp0.obj' && python3 '$TOOLS/mesh_compare.py' '$W/torus.obj' '$W/thp0.obj' --all-vertices"
check "user's GLIBC_TUNABLES kept" bash -c "GLIBC_TUNABLES=glibc.malloc.hugetlb=0 '$QZ' -q compress -f '$W/torus.obj' -o '$W/thp1.qz' && cmp '$W/thp0.qz' '$W/thp1.qz'"
check "default is format 13" bash -c "'$QZ' info --json '$W/ex.qz' | grep -qE '\"format_version\": \"13\.(0|7)\"'"
# The progress line: asked for, it shows each stage (reading with a percentage); not on a pipe otherwise.
check "--progress shows the stages" bash -c "'$QZ' --progress compress -f '$W/torus.obj' -o '$W/prog.qz' 2>'$W/prog.err' >/dev/null && grep -q 'reading .*%' '$W/prog.err' && grep -q 'compressing 240 faces' '$W/prog.err' && '$QZ' --progress decompress -f '$W/prog.qz' -o '$W/prog.obj' 2>'$W/prog2.err' >/dev/null && grep -q 'decompressing' '$W/prog2.err' && python3 '$TOOLS/mesh_compare.py' '$W/torus.obj' '$W/prog.obj' --all-vertices"
check "no progress line on a pipe" bash -c "'$QZ' compress -f '$W/torus.obj' -o '$W/prog3.qz' 2>'$W/prog3.err' >/dev/null && ! grep -q 'reading' '$W/prog3.err'"
check "info names mirror copies" bash -c "'$QZ' -q compress -f -q 14 '$TOOLS/../corpus/vcl_spot_quadrangulated.obj' -o '$W/spot14.qz' && '$QZ' info '$W/spot14.qz' | grep -q 'mirror copies about x' && '$QZ' info --json '$W/spot14.qz' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"mirror_axis\"]==\"x\" and d[\"geometry_mode\"]==\"quantized to 14 bits\", d'"
check "compress --format thesis is format 1" bash -c "'$QZ' -q compress --format thesis '$W/torus.obj' -o '$W/tth.qz' && '$QZ' info --json '$W/tth.qz' | grep -q '\"format_version\": \"1.0\"' && '$QZ' -q decompress '$W/tth.qz' -o '$W/tth.obj' && python3 '$TOOLS/mesh_compare.py' '$W/torus.obj' '$W/tth.obj' --all-vertices"
check "development formats are not written" expect_exit 2 "not in" "$QZ" compress --format 3 "$W/torus.obj" -o "$W/t3.qz"
dev_stream() {  # a format-7 header on a format-9 stream: refused as a development version, by name
  "$QZ" -q compress -f "$W/torus.obj" -o "$W/t7.qz" || return 1
  printf '\x07' | dd of="$W/t7.qz" bs=1 seek=4 conv=notrunc status=none
  "$QZ" decompress "$W/t7.qz" -o "$W/t7.obj" 2>"$W/t7.err"; local rc=$?
  [ "$rc" = 1 ] && grep -q "development version" "$W/t7.err" && [ ! -e "$W/t7.obj" ]
}
check "development formats are refused by name" dev_stream
# Format 9's residual tables: asked for on a small mesh (auto takes them from 65,536 vertices), named by info, exact.
check "--residuals tables" bash -c "'$QZ' -q compress -f --residuals tables '$W/holes.obj' -o '$W/rt.qz' && '$QZ' info '$W/rt.qz' | grep -q 'residual tables' && '$QZ' info --json '$W/rt.qz' | grep -q '\"residuals\": \"tables\"' && '$QZ' -q decompress -f '$W/rt.qz' -o '$W/rt.obj' && python3 '$TOOLS/mesh_compare.py' '$W/holes.obj' '$W/rt.obj' --all-vertices && '$QZ' -q verify --residuals tables -q 11 '$W/holes.obj'"
check "--residuals auto is adaptive on a small mesh" bash -c "'$QZ' -q compress -f '$W/holes.obj' -o '$W/ra.qz' && '$QZ' info --json '$W/ra.qz' | grep -q '\"residuals\": \"adaptive\"'"
check "--residuals names the choices" expect_exit 2 "--residuals: fast not in \\{adaptive,auto,tables\\}" "$QZ" compress --residuals fast "$W/torus.obj" -o "$W/rf.qz"
check "--method names the choices" expect_exit 2 "--method: flat not in \\{delaunay2d,polygon\\}" "$QZ" compress --method flat "$W/torus.obj" -o "$W/mf.qz"
check "--residuals and --method ignore case" bash -c "'$QZ' -q compress -f --residuals Tables --method POLYGON '$W/holes.obj' -o '$W/rc.qz' && '$QZ' info '$W/rc.qz' | grep -q 'residual tables'"
check "--format 5 is not asked for" expect_exit 2 "--format: 5 not in" "$QZ" compress --format 5 "$W/torus.obj" -o "$W/t5.qz"
check "verify --format 1" "$QZ" -q verify --format 1 "$W/holes.obj"
check "export-thesis torus handles" bash -c "'$QZ' -q export-thesis '$W/torus.obj' '$W/tt' && test \$(wc -l < '$W/tt/handles') = 2"
check "decompress to PLY, compress from PLY" bash -c "'$QZ' -q decompress '$W/holes.qz' -o '$W/holes.ply' && head -c 4 '$W/holes.ply' | grep -q ply && '$QZ' -q compress '$W/holes.ply' -o '$W/holes2.qz' && '$QZ' -q decompress '$W/holes2.qz' -o '$W/holes2.obj' && python3 '$TOOLS/mesh_compare.py' '$W/holes.obj' '$W/holes2.obj' --all-vertices"
check "--help teaches" bash -c "'$QZ' --help | grep -q 'vertex order'"
check "--help names the default format (the one compress writes)" bash -c "'$QZ' -q compress -f '$W/torus.obj' -o '$W/tdef.qz' && v=\$('$QZ' info --json '$W/tdef.qz' | grep -o '\"format_version\": \"[0-9]*' | grep -o '[0-9]*\$') && '$QZ' --help | grep -q \"Format \$v (default)\""

# --method delaunay2d (format 4): planar and 2.5D triangle meshes, checked by mesh_compare.py.
planar() { python3 "$SRC/tests/planar_obj.py" "$@"; }
planar jgrid 30 1 "$W/pj.obj"; planar holes 24 2 "$W/ph.obj"; planar terrain 20 3 "$W/pt.obj"
planar clockwise 12 4 "$W/pc.obj"; planar quads 4 5 "$W/pq.obj"
for m in pj ph pt pc; do
  check "delaunay2d compress $m" bash -c "'$QZ' -q compress --method delaunay2d '$W/$m.obj' -o '$W/$m.qz' && '$QZ' info --json '$W/$m.qz' | grep -q '\"format_version\": \"4.0\"'"
  check "delaunay2d decompress $m" "$QZ" -q decompress "$W/$m.qz" -o "$W/$m.back.obj"
  check "delaunay2d mesh_compare $m" python3 "$TOOLS/mesh_compare.py" "$W/$m.obj" "$W/$m.back.obj" --all-vertices
  check "delaunay2d verify $m" "$QZ" -q verify --method delaunay2d "$W/$m.obj"
done
check "delaunay2d info --json flips" bash -c "'$QZ' info --json '$W/pj.qz' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"method\"]==\"delaunay2d\" and d[\"flips\"]>0 and d[\"bytes_connectivity\"]>0, d; assert d[\"bytes_total\"]==d[\"bytes_container\"]+d[\"bytes_connectivity\"]+d[\"bytes_geometry\"], d'"
check "delaunay2d quantized" bash -c "'$QZ' verify --method delaunay2d -q 16 '$W/pt.obj' | grep -q 'quantized to 16 bits'"
check "delaunay2d refuses quads by name" expect_exit 1 "pq.obj:[0-9]+: face 1 has 4 corners; --method delaunay2d codes triangle meshes only" "$QZ" compress --method delaunay2d "$W/pq.obj" -o "$W/pq.qz"
check "delaunay2d refuses a vertical face by name" expect_exit 1 "tet.obj:6: face 2 has zero area in x,y" "$QZ" compress --method delaunay2d "$W/tet.obj" -o "$W/tet4.qz"
check "no output after delaunay2d failure" bash -c "! ls '$W' | grep -qE '^(pq|tet4).qz'"
# Floats of a wide dynamic range sit on no grid of 2^28 steps.
printf 'v 1e-7 0 0\nv 1000.3333 0 0\nv 0 1000.7777 0\nv 1000.1111 1000.9999 0\nf 1 2 3\nf 2 4 3\n' > "$W/offgrid.obj"
check "delaunay2d falls back off the grid with a warning" expect_exit 0 "warning: .*instead of delaunay2d: x and y are not on a decimal or binary grid" "$QZ" compress --method delaunay2d "$W/offgrid.obj" -o "$W/offgrid.qz"
check "--help explains delaunay2d" bash -c "'$QZ' --help | grep -q 'constrained Delaunay triangulation' && '$QZ' compress --help | grep -q 'delaunay2d'"

# Folder mode: every mesh of a folder on several threads, a summary, exit 1 naming each failure.
mkdir -p "$W/batch/in/sub"; cp "$W/cube.obj" "$W/batch/in/"; cp "$W/holes.obj" "$W/batch/in/sub/"
printf 'v 0 0 0\nv 1 0 x\n' > "$W/batch/in/broken.obj"
check "batch compress: exit 1, failure named, others written" bash -c "'$QZ' compress '$W/batch/in' -o '$W/batch/qz' --threads 2 > '$W/batch/sum' 2> '$W/batch/err'; test \$? = 1 && grep -q 'broken.obj:2: bad vertex coordinate' '$W/batch/err' && grep -q '1 of 3 files failed' '$W/batch/err' && grep -q '2 of 3 files ok' '$W/batch/sum' && test -s '$W/batch/qz/cube.qz' && test -s '$W/batch/qz/sub/holes.qz' && test ! -e '$W/batch/qz/broken.qz'"
check "batch decompress round trip" bash -c "'$QZ' -q decompress '$W/batch/qz' -o '$W/batch/back' && python3 '$TOOLS/mesh_compare.py' '$W/holes.obj' '$W/batch/back/sub/holes.obj' --all-vertices"
check "batch -o must be a folder" expect_exit 1 "must name a folder" "$QZ" compress "$W/batch/in" -o "$W/cube.obj"

# Standard input and output as "-": a pipe through compress and decompress, the same bytes as
# a file, messages on stderr only (stdout carries the data), info and verify from stdin.
check "pipe compress - | decompress -" bash -c "cat '$W/holes.obj' | '$QZ' compress - | '$QZ' decompress - > '$W/pipe.obj' && python3 '$TOOLS/mesh_compare.py' '$W/holes.obj' '$W/pipe.obj' --all-vertices"
check "compress -o - writes the file's bytes" bash -c "'$QZ' -q compress -f '$W/holes.obj' -o '$W/hf.qz' && '$QZ' compress '$W/holes.obj' -o - 2>'$W/pipe.err' | cmp - '$W/hf.qz' && grep -q '<stdout>' '$W/pipe.err'"
check "decompress -o - is the file's OBJ" bash -c "'$QZ' -q decompress -f '$W/hf.qz' -o '$W/hf.obj' && '$QZ' decompress '$W/hf.qz' -o - 2>/dev/null | cmp - '$W/hf.obj'"
check "info - reads a stream" bash -c "'$QZ' info --json - < '$W/hf.qz' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"file\"]==\"<stdin>\" and d[\"kind\"]==\"qz\", d'"
check "info - reads a mesh" bash -c "'$QZ' info --json - < '$W/holes.obj' | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"kind\"]==\"mesh\" and d[\"faces\"]>0, d'"
# Vertex colours at 8 bits: k / 255 within 1/510 of the 6-decimal text, smaller than lossless; verify
# accepts them within that bound.
python3 -c "
import random; random.seed(5)
for l in open('$W/torus.obj'):
    print(l.rstrip() + (' %.6f %.6f %.6f' % tuple(random.random() for _ in range(3)) if l.startswith('v ') else ''))" > "$W/rgb.obj"
check "compress --quantize-color 8" bash -c "'$QZ' -q compress -f '$W/rgb.obj' -o '$W/rgb0.qz' && '$QZ' -q compress -f --quantize-color 8 '$W/rgb.obj' -o '$W/rgb8.qz' && test \$(stat -c %s '$W/rgb8.qz') -lt \$(stat -c %s '$W/rgb0.qz') && '$QZ' info '$W/rgb8.qz' | grep -q 'bytes / 255.0f' && '$QZ' -q decompress -f '$W/rgb8.qz' -o '$W/rgb8.obj' && python3 -c \"
import sys
def colours(path):  # position -> colour (lossless positions: the same floats; the order is the codec's)
    return {tuple(map(float, l.split()[1:4])): list(map(float, l.split()[4:])) for l in open(path) if l.startswith('v ')}
a, b = colours('$W/rgb.obj'), colours('$W/rgb8.obj')
assert a.keys() == b.keys() and all(abs(x - y) <= 1 / 510 + 1e-6 and abs(y * 255 - round(y * 255)) < 1e-3 for k in a for x, y in zip(a[k], b[k])), 'colour off'
\""
check "verify --quantize-color 8" "$QZ" -q verify --quantize-color 8 "$W/rgb.obj"
check "verify -" bash -c "'$QZ' verify - < '$W/holes.obj' | grep -q '<stdin>: identical'"
check "decompress - names <stdin> in errors" expect_exit 1 "<stdin>: .*magic" bash -c "printf garbage | '$QZ' decompress -"
refuses_terminal() {  # under a pseudo-terminal (script), binary output to stdout is refused
  local out; out=$(script -qec "'$QZ' compress '$W/holes.obj' -o -" /dev/null); local rc=$?
  [ "$rc" = 1 ] && grep -q "terminal" <<<"$out"
}
check "compress -o - refuses a terminal" refuses_terminal
# JSON strings are escaped (a file name with a quote and a backslash).
odd_name() {
  local f="$W/we\"ird\\name.obj"; cp "$W/holes.obj" "$f"
  "$QZ" info --json "$f" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["file"]==sys.argv[1], d' "$f"
}
check "info --json escapes the file name" odd_name
# Messy input: info names the first problem with its line, from one encode.
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3 4\nf 1 2 5\n' > "$W/flip.obj"
check "info names a messy mesh's line" bash -c "'$QZ' info '$W/flip.obj' | grep -q 'codec: messy: .*flip.obj:7'"
# Parts and threads: the same bytes for every thread count, the same mesh back, info says so.
gen irrtorus 30 30 --jitter 0.2 --shuffle --seed 5 -o "$W/irr.obj"
check "--threads: the same bytes" bash -c "'$QZ' -q compress -f '$W/irr.obj' -o '$W/p1.qz' --part-faces 2000 --threads 1 && '$QZ' -q compress -f '$W/irr.obj' -o '$W/p2.qz' --part-faces 2000 --threads 2 && cmp '$W/p1.qz' '$W/p2.qz'"
check "info says parts" bash -c "'$QZ' info '$W/p1.qz' | grep -q 'in [0-9]* parts' && '$QZ' info --json '$W/p1.qz' | python3 -c 'import json,sys; assert json.load(sys.stdin)[\"parts\"] >= 2'"
check "parts decompress on threads" bash -c "'$QZ' -q decompress -f '$W/p1.qz' -o '$W/p1.ply' --threads 1 && '$QZ' -q decompress -f '$W/p1.qz' -o '$W/p2.ply' --threads 3 && cmp '$W/p1.ply' '$W/p2.ply' && '$QZ' -q decompress -f '$W/p1.qz' -o '$W/p1.obj' && python3 '$TOOLS/mesh_compare.py' '$W/irr.obj' '$W/p1.obj' --all-vertices"
# OBJ part by part: each part's v lines, then its f lines; the same text to a file, to standard
# output and for every thread count; a stream cut short leaves no file.
check "parts decompress to OBJ part by part" bash -c "'$QZ' -q decompress -f '$W/p1.qz' -o '$W/p3.obj' --threads 2 && cmp '$W/p1.obj' '$W/p3.obj' && '$QZ' decompress '$W/p1.qz' -o - 2>/dev/null | cmp - '$W/p1.obj' && python3 -c 'import sys; t=[l[0] for l in open(sys.argv[1]) if l[:2] in (\"v \",\"f \")]; assert any(a==\"f\" and b==\"v\" for a,b in zip(t,t[1:])), \"not interleaved\"' '$W/p1.obj'"
check "parts to OBJ: a cut stream leaves no file" bash -c "head -c \$(( \$(stat -c %s '$W/p1.qz') * 2 / 3 )) '$W/p1.qz' > '$W/cut.qz' && rm -f '$W/cut.obj' && ! '$QZ' -q decompress '$W/cut.qz' -o '$W/cut.obj' 2>/dev/null && [ ! -e '$W/cut.obj' ] && [ -z \"\$(ls '$W' | grep -i 'cut.obj.')\" ]"
# decompress - decodes a stream in parts while it arrives: with two thirds of it in a pipe,
# the progress line already counts parts (the rest is held back until it does, 10 s at most).
arriving() {
  local fifo="$W/arrive.fifo" n; rm -f "$fifo" "$W/arrive.obj"; mkfifo "$fifo"
  n=$(( $(stat -c %s "$W/p1.qz") * 2 / 3 ))
  "$QZ" --progress decompress - -o "$W/arrive.obj" --threads 1 <"$fifo" 2>"$W/arrive.err" & local pid=$!
  exec 3>"$fifo"; head -c "$n" "$W/p1.qz" >&3
  local early=1 i; for i in $(seq 100); do grep -Eq '\] [1-9][0-9]?%' "$W/arrive.err" && { early=0; break; }; sleep 0.1; done
  tail -c +$((n + 1)) "$W/p1.qz" >&3; exec 3>&-
  wait "$pid" && [ "$early" = 0 ] && cmp "$W/arrive.obj" "$W/p1.obj"
}
check "decompress - decodes parts as they arrive" timeout 60 bash -c "$(declare -f arriving); W='$W' QZ='$QZ' arriving"
check "decompress - of a stream needing the whole (attributes)" bash -c "'$QZ' -q compress -f '$TOOLS/../corpus/osd_catmark_car.obj' -o '$W/car.qz' && '$QZ' -q decompress -f '$W/car.qz' -o '$W/car.obj' && '$QZ' -q decompress - -o '$W/car2.obj' < '$W/car.qz' && cmp '$W/car.obj' '$W/car2.obj'"
check "decompress - of a cut stream leaves no file" bash -c "rm -f '$W/cut2.obj' && ! '$QZ' -q decompress - -o '$W/cut2.obj' < '$W/cut.qz' 2>'$W/cut2.err' && grep -q '<stdin>: .*truncated' '$W/cut2.err' && [ ! -e '$W/cut2.obj' ] && [ -z \"\$(ls '$W' | grep -i 'cut2.obj.')\" ]"
# A binary PLY whose faces come in compact runs (a stream in parts, decoded) is compressed run by
# run as it is read (tools/quadzip/ply_parts.h); one in another order (the OBJ's shuffled faces)
# is parsed and coded whole. Both come back as they were.
check "PLY in parts order: read part by part" bash -c "'$QZ' -q decompress -f '$W/p1.qz' -o '$W/runs.ply' && '$QZ' compress -f '$W/runs.ply' -o '$W/runs1.qz' --part-faces 2000 --threads 1 | grep -q 'in 3 parts, read part by part' && '$QZ' -q compress -f '$W/runs.ply' -o '$W/runs2.qz' --part-faces 2000 --threads 2 && cmp '$W/runs1.qz' '$W/runs2.qz' && '$QZ' -q decompress -f '$W/runs1.qz' -o '$W/runs.obj' && python3 '$TOOLS/mesh_compare.py' '$W/irr.obj' '$W/runs.obj' --all-vertices"
check "PLY in parts order, --strict: checked whole" bash -c "'$QZ' compress -f '$W/runs.ply' -o '$W/runss.qz' --part-faces 2000 --strict > '$W/runss.txt' && grep -q 'in 3 parts' '$W/runss.txt' && ! grep -q 'part by part' '$W/runss.txt'"
check "PLY in parts order, quantized" bash -c "'$QZ' compress -f '$W/runs.ply' -o '$W/runsq.qz' --part-faces 2000 -q 14 | grep -q 'read part by part' && '$QZ' -q decompress -f '$W/runsq.qz' -o '$W/runsq.obj' && python3 '$TOOLS/geom_compare.py' '$W/irr.obj' '$W/runsq.obj'"
python3 - "$W/irr.obj" "$W/shuffled.ply" <<'PY'
import struct, sys
v, f = [], []
for line in open(sys.argv[1]):
    w = line.split()
    if w and w[0] == 'v': v.append([float(x) for x in w[1:4]])
    elif w and w[0] == 'f': f.append([int(x.split('/')[0]) - 1 for x in w[1:]])
with open(sys.argv[2], 'wb') as out:
    out.write(f'ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\nelement face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n'.encode())
    for p in v: out.write(struct.pack('<3f', *p))
    for c in f: out.write(struct.pack(f'<B{len(c)}i', len(c), *c))
PY
check "PLY of shuffled faces: coded whole" bash -c "'$QZ' compress -f '$W/shuffled.ply' -o '$W/shuf.qz' --part-faces 2000 > '$W/shuf.txt' && grep -q 'in 3 parts' '$W/shuf.txt' && ! grep -q 'part by part' '$W/shuf.txt' && '$QZ' -q decompress -f '$W/shuf.qz' -o '$W/shuf.obj' && python3 '$TOOLS/mesh_compare.py' '$W/irr.obj' '$W/shuf.obj' --all-vertices"
check "--part-faces 0 codes whole" bash -c "'$QZ' -q compress -f '$W/irr.obj' -o '$W/p0.qz' --part-faces 0 && ! '$QZ' info '$W/p0.qz' | grep -q parts"
check "--version" bash -c "'$QZ' --version | grep -Eq '^quadzip [0-9]+\.[0-9]+\.[0-9]+ '"

echo "cli: $pass passed, $fail failed"
[ "$fail" = 0 ]
