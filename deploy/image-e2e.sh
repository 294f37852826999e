#!/usr/bin/env bash
# End-to-end test of the container image, without a Docker engine or a registry:
#   1. makes the debian:bookworm / bookworm-slim base images if missing (deploy/make-base-images.sh)
#   2. podman build --isolation chroot --pull=never -t slithers:<version> .   (version: CMakeLists.txt)
#   3. checks the image's config (non-root numeric USER, EXPOSE 50051, VOLUME, HEALTHCHECK, STOPSIGNAL)
#      and that ldd finds every library of both binaries inside the image
#   4. podman image mount + chroot: starts the image's slithers-server as the image's user on a
#      loopback port, on the image's read-only root filesystem, with a writable model volume that
#      holds the Kubernetes ConfigMap's model file (deploy/k8s/configmap.yaml)
#   5. runs the image's HEALTHCHECK command (passes while serving, fails once the server stopped);
#      with the image's own CLI: `slithers health`, `slithers robots` (the ConfigMap model is hosted),
#      a streamed plan of the paper's sine wave (200 steps at dt = 0.1 s, final error tiny), the
#      same plan with the ConfigMap model (same result), then a plan in flight while the server
#      gets SIGTERM (the plan completes within the grace period and the server exits 0)
#   6. production settings: the server with TLS (a test CA and certificate made here with openssl)
#      and a bearer-token file; health, the image's HEALTHCHECK and a plan over TLS with the CA from
#      SLITHERS_TLS_CA (as the deploy/k8s-tls probes do), a plaintext client refused, a model
#      delete refused without a token (the model stays) and done with the write token
#   7. cleans up: unmounts, removes every image and build container it made (not the base images)
#
#   deploy/image-e2e.sh            (as root; needs podman, debootstrap, unshare, python3 + PyYAML)
#
# Env: SLITHERS_E2E_JOBS (build parallelism, default 2), SLITHERS_E2E_KEEP_IMAGE=1 (keep the
#      built image), SLITHERS_E2E_WORKDIR (keep logs there instead of a temporary directory),
#      SLITHERS_E2E_CACHE=1 (build with --layers and keep the layer cache for the next run; by
#      default no intermediate layers are committed and everything the build made is removed),
#      SLITHERS_E2E_NO_BUILD=1 (test the existing slithers:<version> image, keep it),
#      SLITHERS_E2E_SOURCE=head (build from the last commit, `git archive HEAD`, instead of the
#      working tree as it is: for a checkout where others have uncommitted work in progress).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(dirname "$here")"
t0=$(date +%s)
log() { printf '[image-e2e %4ds] %s\n' "$(( $(date +%s) - t0 ))" "$*"; }
fail() { printf '[image-e2e %4ds] FAIL: %s\n' "$(( $(date +%s) - t0 ))" "$*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "needs root (podman image mount, chroot, unshare)"
for tool in podman unshare chroot; do
  command -v "$tool" >/dev/null || fail "'$tool' missing (scripts/install-deps.sh container)"
done
PY=python3
"$PY" -c 'import yaml' 2>/dev/null || PY=/usr/bin/python3
"$PY" -c 'import yaml' 2>/dev/null || fail "python3 with PyYAML missing (scripts/install-deps.sh test)"

version="$(sed -n 's/^project(slithers VERSION \([0-9][0-9.]*\).*/\1/p' "$repo/CMakeLists.txt")"
[ -n "$version" ] || fail "no project(slithers VERSION x.y.z) in CMakeLists.txt"
image="localhost/slithers:${version}"   # podman's name for `-t slithers:<version>`
jobs="${SLITHERS_E2E_JOBS:-2}"
cache="${SLITHERS_E2E_CACHE:-0}"
layers=false; [ "$cache" = 1 ] && layers=true

if [ -n "${SLITHERS_E2E_WORKDIR:-}" ]; then work="$SLITHERS_E2E_WORKDIR"; mkdir -p "$work"; keep_work=1
else work="$(mktemp -d /var/tmp/slithers-e2e.XXXXXX)"; keep_work=0; fi
models="$work/models"; out="$work/out"
mkdir -p "$models" "$out"

server_pid=""; mounted=0; images_before=""; phase="setup"
cleanup() {
  local rc=$?
  set +e
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"; sleep 2; kill -KILL "$server_pid" 2>/dev/null; wait "$server_pid" 2>/dev/null
  fi
  [ $mounted -eq 1 ] && podman image umount "$image" >/dev/null
  if [ -n "$images_before" ] && [ "${SLITHERS_E2E_KEEP_IMAGE:-0}" != 1 ] && [ "$cache" != 1 ]; then
    # Every image that appeared during this run, except the base images.
    local keep new
    keep="$(podman image inspect --format '{{.Id}}' docker.io/library/debian:bookworm \
              docker.io/library/debian:bookworm-slim 2>/dev/null)"
    new="$(comm -13 <(echo "$images_before") <(podman images -a -q --no-trunc | sort -u) \
             | grep -vxF -f <(echo "${keep:-none}") || true)"
    [ -n "$new" ] && podman rmi -f $new >/dev/null 2>&1
    podman rmi -f "$image" >/dev/null 2>&1
  elif [ "${SLITHERS_E2E_KEEP_IMAGE:-0}" != 1 ]; then
    podman rmi "$image" >/dev/null 2>&1   # keep the layer cache (SLITHERS_E2E_CACHE=1)
  fi
  if [ $rc -ne 0 ]; then
    echo "---- failed in phase: $phase; logs in $work" >&2
    for f in "$work"/server*.log; do [ -f "$f" ] && { echo "---- $f (tail)" >&2; tail -n 30 "$f" >&2; }; done
  elif [ $keep_work -eq 0 ]; then
    rm -rf --one-file-system "$work"
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---- 1. base images ---------------------------------------------------------------------------
phase="base images"
"$here/make-base-images.sh"
images_before="$(podman images -a -q --no-trunc | sort -u)"

# ---- 2. build ----------------------------------------------------------------------------------
phase="podman build"
context="$repo"
if [ "${SLITHERS_E2E_NO_BUILD:-0}" = 1 ]; then
  podman image exists "$image" || fail "SLITHERS_E2E_NO_BUILD=1 but there is no $image"
  SLITHERS_E2E_KEEP_IMAGE=1; images_before=""; build_s=0
  log "not building: testing the existing $image"
else
  if [ "${SLITHERS_E2E_SOURCE:-tree}" = head ]; then
    context="$work/context"; rm -rf "$context"; mkdir -p "$context"
    git -C "$repo" archive --format=tar HEAD | tar -x -C "$context"
    log "context: git archive HEAD ($(git -C "$repo" rev-parse --short HEAD))"
  fi
  log "building $image (podman build --isolation chroot, -j$jobs); log: $work/build.log"
  tb=$(date +%s)
  podman build --isolation chroot --pull=never --format docker --force-rm --layers="$layers" \
    --build-arg JOBS="$jobs" --build-arg VERSION="$version" \
    -t "slithers:${version}" -f "$context/Dockerfile" "$context" >"$work/build.log" 2>&1 \
    || { tail -n 40 "$work/build.log" >&2; fail "podman build failed"; }
  build_s=$(( $(date +%s) - tb ))
fi
log "built in ${build_s} s: $(podman image inspect --format '{{.Size}}' "$image" | awk '{printf "%.0f MB", $1/1e6}')"

# ---- 3. image configuration --------------------------------------------------------------------
phase="image config"
podman image inspect --format '{{json .}}' "$image" >"$work/config.json"
"$PY" - "$work/config.json" <<'EOF' || fail "image configuration"
import json, sys
d = json.load(open(sys.argv[1]))
d = d[0] if isinstance(d, list) else d
c = d["Config"]
problems = []
user = c.get("User", "")
uid = user.split(":")[0]
if not uid.isdigit() or int(uid) == 0:
    problems.append(f"USER must be a numeric non-root uid, got {user!r}")
if "50051/tcp" not in (c.get("ExposedPorts") or {}):
    problems.append(f"EXPOSE 50051 missing: {c.get('ExposedPorts')}")
if "/var/lib/slithers/models" not in (c.get("Volumes") or {}):
    problems.append(f"VOLUME /var/lib/slithers/models missing: {c.get('Volumes')}")
if c.get("StopSignal") not in ("SIGTERM", "15"):
    problems.append(f"STOPSIGNAL SIGTERM missing: {c.get('StopSignal')!r}")
hc = (d.get("Healthcheck") or d.get("HealthCheck") or c.get("Healthcheck") or {}).get("Test") or []
if not any("slithers health" in part or part == "health" for part in hc):
    problems.append(f"HEALTHCHECK with `slithers health` missing: {hc}")
env = dict(e.split("=", 1) for e in c.get("Env", []))
if env.get("SLITHERS_LISTEN") != "0.0.0.0:50051":
    problems.append(f"ENV SLITHERS_LISTEN=0.0.0.0:50051 missing: {env.get('SLITHERS_LISTEN')!r}")
for p in problems:
    print("image config:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
EOF
mnt="$(podman image mount "$image")"; mounted=1
for bin in slithers-server slithers; do
  [ -x "$mnt/usr/local/bin/$bin" ] || fail "/usr/local/bin/$bin missing from the image"
  chroot "$mnt" /usr/bin/ldd "/usr/local/bin/$bin" >"$work/ldd-$bin.txt" 2>&1 || fail "ldd $bin failed"
  if grep -q 'not found' "$work/ldd-$bin.txt"; then grep 'not found' "$work/ldd-$bin.txt" >&2; fail "$bin: libraries missing"; fi
done
extra="$(ls "$mnt/usr/local/bin")"
[ "$extra" = "$(printf 'slithers\nslithers-server')" ] || fail "the image should hold only the two binaries, has: $extra"
log "image config ok; ldd: every library of both binaries found ($(wc -l <"$work/ldd-slithers-server.txt") for the server)"

# The image's user, numerically (chroot --userspec would resolve names with the host's passwd).
user="$(podman image inspect --format '{{.Config.User}}' "$image")"
uid="${user%%:*}"; gid="${user#*:}"; [ "$gid" = "$user" ] && gid=""
if ! [[ "$uid" =~ ^[0-9]+$ ]]; then uid="$(awk -F: -v u="$uid" '$1==u{print $3}' "$mnt/etc/passwd")"; fi
if [ -z "$gid" ]; then gid="$(awk -F: -v u="$uid" '$3==u{print $4}' "$mnt/etc/passwd")"; fi
if ! [[ "$gid" =~ ^[0-9]+$ ]]; then gid="$(awk -F: -v g="$gid" '$1==g{print $3}' "$mnt/etc/group")"; fi
[ -n "$uid" ] && [ "$uid" != 0 ] && [ -n "$gid" ] || fail "cannot resolve the image's user '$user'"
chown "$uid:$gid" "$models" "$out"

# The model volume holds the ConfigMap's model files, as the Deployment's init container does.
"$PY" - "$repo/deploy/k8s/configmap.yaml" "$models" <<'EOF' || fail "deploy/k8s/configmap.yaml"
import json, os, sys, yaml
cm = yaml.safe_load(open(sys.argv[1]))
for key, text in cm["data"].items():
    name = json.loads(text)["name"]
    assert key == name + ".json", f"key {key} should be {name}.json"
    with open(os.path.join(sys.argv[2], key), "w") as f:
        f.write(text)
EOF
chown "$uid:$gid" "$models"/*.json
site_model="$(basename "$(ls "$models"/*.json | head -n1)" .json)"

# ---- 4. start the server from the image --------------------------------------------------------
phase="server start"
mapfile -t image_env < <(podman image inspect --format '{{range .Config.Env}}{{println .}}{{end}}' "$image" | sed '/^$/d')
port="$("$PY" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
addr="127.0.0.1:$port"

# in_image CMD...: runs CMD from the image's filesystem as the image's user, in a private mount
# namespace with the model volume, /tmp (= $out), /proc and /dev mounted; the root stays read-only.
in_image() {
  exec unshare --mount --propagation private -- /bin/sh -c '
    set -e
    mnt=$1 models=$2 out=$3 user=$4; shift 4
    mount --bind "$models" "$mnt/var/lib/slithers/models"
    mount --bind "$out" "$mnt/tmp"
    mount -t proc proc "$mnt/proc"
    mount --rbind /dev "$mnt/dev"
    exec chroot --userspec="$user" "$mnt" "$@"' sh "$mnt" "$models" "$out" "$uid:$gid" \
    /usr/bin/env -i "${image_env[@]}" HOME=/var/lib/slithers "$@"
}
# Extra environment of the server and of the CLI (phase 6 sets TLS and token variables).
server_env=()
cli_env=()
cli() { (in_image "${cli_env[@]}" /usr/local/bin/slithers "$@"); }

start_server() {  # start_server LOGFILE
  (in_image SLITHERS_LISTEN="$addr" SLITHERS_REPLICA_ID=image-e2e "${server_env[@]}" /usr/local/bin/slithers-server) \
    >"$1" 2>&1 &
  server_pid=$!

  for _ in $(seq 1 100); do
    kill -0 "$server_pid" 2>/dev/null || { wait "$server_pid" || true; server_pid=""; tail -n 20 "$1" >&2; fail "server exited at start"; }
    if cli health --server "$addr" >"$work/health.txt" 2>&1; then return 0; fi
    sleep 0.2
  done
  fail "server not healthy after 20 s: $(cat "$work/health.txt")"
}

stop_server() {  # stop_server: SIGTERM, expect exit code 0; sets stop_ms
  local ts rc=0
  ts=$(date +%s%N)
  kill -TERM "$server_pid"
  wait "$server_pid" || rc=$?
  stop_ms=$(( ($(date +%s%N) - ts) / 1000000 ))
  server_pid=""
  [ $rc -eq 0 ] || fail "server exited with $rc after SIGTERM (expected 0)"
}

ts=$(date +%s%N)
start_server "$work/server.log"
log "server (uid $uid, read-only root) healthy on $addr in $(( ($(date +%s%N) - ts) / 1000000 )) ms: $(tr '\n' ' ' <"$work/health.txt")"

# The image's own HEALTHCHECK command, as an engine would run it (it reads SLITHERS_LISTEN's port).
phase="healthcheck"
mapfile -d '' -t hc_cmd < <("$PY" - "$work/config.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d = d[0] if isinstance(d, list) else d
test = (d.get("Healthcheck") or d.get("HealthCheck") or d["Config"].get("Healthcheck"))["Test"]
argv = test[1:] if test[0] == "CMD" else ["/bin/sh", "-c", test[1]]
sys.stdout.write("\0".join(argv) + "\0")
EOF
)
(in_image SLITHERS_LISTEN="$addr" "${hc_cmd[@]}") >"$work/healthcheck.txt" 2>&1 \
  || fail "the image's HEALTHCHECK failed against a healthy server: $(cat "$work/healthcheck.txt")"
log "HEALTHCHECK (${hc_cmd[*]}): exit 0"

# ---- 5. talk to it with the image's CLI --------------------------------------------------------
phase="robots"
cli robots --server "$addr" >"$work/robots.txt" 2>&1 || { cat "$work/robots.txt" >&2; fail "slithers robots"; }
grep -q "husky_ur5e" "$work/robots.txt" || fail "built-in husky_ur5e not listed: $(cat "$work/robots.txt")"
grep -q "$site_model" "$work/robots.txt" || fail "ConfigMap model $site_model not hosted: $(cat "$work/robots.txt")"
log "robots: built-in husky_ur5e and the ConfigMap's $site_model hosted"

check_csv() {  # check_csv FILE [REFERENCE]: 200 rows, finite, final error tiny; equal to REFERENCE
  "$PY" - "$@" <<'EOF'
import csv, math, sys
def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows
rows = load(sys.argv[1])
assert len(rows) == 200, f"{sys.argv[1]}: {len(rows)} rows, expected 200 (T = 20 s, dt = 0.1 s)"
for col in ("step", "t", "pos_err_m", "rot_err_rad", "ee_x", "base_x", "status"):
    assert col in rows[0], f"column {col} missing: {list(rows[0])}"
for i, r in enumerate(rows):
    for k, v in r.items():
        if k != "status":
            try:
                x = float(v)
            except ValueError:
                continue
            assert math.isfinite(x), f"row {i + 1}: {k} = {v}"
last = rows[-1]
pos, rot = float(last["pos_err_m"]), float(last["rot_err_rad"])
assert pos < 1e-3 and rot < 1e-3, f"final error too large: {pos} m, {rot} rad"
late = max(float(r["pos_err_m"]) for r in rows if float(r["t"]) > 2.0)
print(f"rows={len(rows)} final_pos_err={pos:.3g} m final_rot_err={rot:.3g} rad max_pos_err_after_2s={late:.3g} m")
if len(sys.argv) > 2:
    ref = load(sys.argv[2])
    assert len(ref) == len(rows)
    worst = 0.0
    quats = [c[:-2] for c in rows[0] if c.endswith("_qw")]  # q and -q are the same rotation
    for a, b in zip(rows, ref):
        for k in a:
            if k in ("solve_time_us", "iterations", "status") or any(k.startswith(q + "q") for q in quats):
                continue
            try:
                worst = max(worst, abs(float(a[k]) - float(b[k])))
            except ValueError:
                assert a[k] == b[k], f"{k}: {a[k]} vs {b[k]}"
        for q in quats:
            qa = [float(a[q + "q" + c]) for c in "wxyz"]
            qb = [float(b[q + "q" + c]) for c in "wxyz"]
            worst = max(worst, min(max(abs(x - y) for x, y in zip(qa, qb)),
                                   max(abs(x + y) for x, y in zip(qa, qb))))
    assert worst < 1e-6, f"differs from the built-in model's plan by {worst}"
    print(f"equal to the built-in model's plan within {worst:.3g}")
EOF
}

phase="plan sine"
ts=$(date +%s%N)
cli plan --robot husky_ur5e --path sine --dt 0.1 --csv /tmp/sine.csv --server "$addr" >"$work/plan.txt" 2>&1 \
  || { tail -n 20 "$work/plan.txt" >&2; fail "slithers plan (sine)"; }
plan_ms=$(( ($(date +%s%N) - ts) / 1000000 ))
summary="$(check_csv "$out/sine.csv")" || fail "sine plan result"
log "plan sine (husky_ur5e) streamed in $plan_ms ms: $summary"

phase="plan sine (ConfigMap model)"
cli plan --robot "$site_model" --path sine --dt 0.1 --csv /tmp/sine-site.csv --server "$addr" >"$work/plan-site.txt" 2>&1 \
  || { tail -n 20 "$work/plan-site.txt" >&2; fail "slithers plan --robot $site_model"; }
summary="$(check_csv "$out/sine-site.csv" "$out/sine.csv")" || fail "plan with the ConfigMap model"
log "plan sine ($site_model): ${summary//$'\n'/; }"

phase="stop"
stop_server
log "SIGTERM (idle): exit 0 in $stop_ms ms"
if (in_image SLITHERS_LISTEN="$addr" "${hc_cmd[@]}") >"$work/healthcheck-down.txt" 2>&1; then
  fail "the image's HEALTHCHECK passed with the server stopped"
fi
log "HEALTHCHECK with the server stopped: fails ($(head -n1 "$work/healthcheck-down.txt"))"

# ---- 6. graceful drain: SIGTERM while a plan streams -------------------------------------------
# A long sine wave (1000 s = 10000 steps) so that the plan is still streaming when the signal comes.
phase="drain"
drain_steps=10000
start_server "$work/server-drain.log"
(cli plan --robot husky_ur5e --path sine --dt 0.1 --duration 1000 --csv /tmp/drain.csv --server "$addr" \
   >"$work/plan-drain.txt" 2>&1) &
plan_pid=$!
# SIGTERM once steps arrive (without a terminal the CLI prints one "step k/N ..." line per step).
for _ in $(seq 1 400); do
  grep -q '^step ' "$work/plan-drain.txt" 2>/dev/null && break
  kill -0 "$plan_pid" 2>/dev/null || break
  sleep 0.05
done
stop_server
plan_rc=0; wait "$plan_pid" || plan_rc=$?
[ $plan_rc -eq 0 ] || { tail -n 20 "$work/plan-drain.txt" >&2; fail "the in-flight plan failed during shutdown (exit $plan_rc)"; }
rows=$(( $(wc -l <"$out/drain.csv") - 1 ))
[ "$rows" -eq "$drain_steps" ] || fail "the in-flight plan has $rows rows, expected $drain_steps"
in_flight="$(sed -n 's/.*refusing new calls, \([0-9]*\) in flight.*/\1/p' "$work/server-drain.log" | head -n1)"
if [ "${in_flight:-0}" -ge 1 ]; then
  log "SIGTERM during a plan ($in_flight in flight): the plan completed ($rows rows), server exit 0 after $stop_ms ms"
else
  log "SIGTERM came after the plan had finished (drain not exercised): server exit 0 in $stop_ms ms"
fi

# ---- 6. TLS and a bearer token, as in production ----------------------------------------------
# A test CA and a server certificate for 127.0.0.1 and the Service name, made here (none is
# committed); the files sit in the image's /tmp (= $out), readable by the image's user only.
phase="tls"
command -v openssl >/dev/null || fail "openssl not found (scripts/install-deps.sh test)"
tls="$out/tls"
mkdir -p "$tls"
(
  cd "$tls"
  umask 077
  openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 \
    -subj /CN=slithers-e2e-ca -keyout ca.key -out ca.crt
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj /CN=slithers \
    -keyout tls.key -out tls.csr
  printf 'subjectAltName=DNS:slithers,IP:127.0.0.1\nextendedKeyUsage=serverAuth\n' >san.ext
  openssl x509 -req -in tls.csr -CA ca.crt -CAkey ca.key -set_serial 1 -days 2 -extfile san.ext -out tls.crt
  printf '%s write\n' "$(openssl rand -hex 24)" >tokens
) >"$work/openssl.txt" 2>&1 || { cat "$work/openssl.txt" >&2; fail "openssl could not make the test certificates"; }
chown -R "$uid:$gid" "$tls"
token="$(cut -d' ' -f1 "$tls/tokens")"
server_env=(SLITHERS_TLS_CERT=/tmp/tls/tls.crt SLITHERS_TLS_KEY=/tmp/tls/tls.key
            SLITHERS_AUTH_TOKEN_FILE=/tmp/tls/tokens SLITHERS_AUTH_SCOPE=writes)
cli_env=(SLITHERS_TLS_CA=/tmp/tls/ca.crt)
start_server "$work/server-tls.log"
grep -q 'TLS' "$work/server-tls.log" || fail "the server did not report TLS at start: $(head -n 5 "$work/server-tls.log")"
log "server with TLS and a token file healthy over TLS: $(tr '\n' ' ' <"$work/health.txt")"
(in_image SLITHERS_LISTEN="$addr" "${cli_env[@]}" "${hc_cmd[@]}") >"$work/healthcheck-tls.txt" 2>&1 \
  || fail "the image's HEALTHCHECK with SLITHERS_TLS_CA failed: $(cat "$work/healthcheck-tls.txt")"
rc=0; (in_image /usr/local/bin/slithers health --server "$addr") >"$work/plaintext.txt" 2>&1 || rc=$?
[ $rc -eq 3 ] || fail "a plaintext client against the TLS server: exit $rc, expected 3: $(cat "$work/plaintext.txt")"
log "HEALTHCHECK over TLS: exit 0; a plaintext client: exit 3 ($(head -n1 "$work/plaintext.txt" | cut -c1-80))"
cli plan --robot husky_ur5e --path sine --dt 0.1 --csv /tmp/sine-tls.csv --server "$addr" >"$work/plan-tls.txt" 2>&1 \
  || { tail -n 20 "$work/plan-tls.txt" >&2; fail "slithers plan over TLS"; }
summary="$(check_csv "$out/sine-tls.csv" "$out/sine.csv")" || fail "plan over TLS"
log "plan sine over TLS: ${summary//$'\n'/; }"
rc=0; cli robot delete "$site_model" --server "$addr" >"$work/delete-notoken.txt" 2>&1 || rc=$?
[ $rc -eq 5 ] || fail "robot delete without a token: exit $rc, expected 5: $(cat "$work/delete-notoken.txt")"
grep -q UNAUTHENTICATED "$work/delete-notoken.txt" || fail "no UNAUTHENTICATED: $(cat "$work/delete-notoken.txt")"
cli robots --server "$addr" >"$work/robots-tls.txt" 2>&1 || fail "slithers robots over TLS"
grep -q "$site_model" "$work/robots-tls.txt" || fail "a refused delete removed $site_model"
[ -f "$models/$site_model.json" ] || fail "a refused delete removed $models/$site_model.json"
cli_env+=(SLITHERS_TOKEN="$token")
cli robot delete "$site_model" --server "$addr" >"$work/delete-token.txt" 2>&1 \
  || fail "robot delete with the write token: $(cat "$work/delete-token.txt")"
[ ! -f "$models/$site_model.json" ] || fail "robot delete with the token left $models/$site_model.json"
log "robot delete $site_model: without a token exit 5 (UNAUTHENTICATED, model kept); with the write token done"
stop_server
log "SIGTERM (TLS server): exit 0 in $stop_ms ms"

phase="done"
log "PASS in $(( $(date +%s) - t0 )) s (build ${build_s} s)"
