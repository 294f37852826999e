#!/usr/bin/env python3
"""Cross-checks of the deployment files (run by ctest, tests/deploy/CMakeLists.txt).

The port the server listens on by default (server/ source), the Dockerfile (EXPOSE, ENV, USER,
VOLUME, HEALTHCHECK, STOPSIGNAL), the Kubernetes manifests (container port, gRPC probes, both
Services, HPA, PDB, ConfigMap model files), deploy/compose.yaml and the image that
deploy/image-e2e.sh builds must all agree.

  check_manifests.py SOURCE_DIR            the checks (unittest; PyYAML)
  check_manifests.py SOURCE_DIR --kustomize also render deploy/k8s with `kubectl kustomize`
                                           (fails when kubectl is absent)
"""
import json
import os
import re
import shutil
import subprocess
import sys
import unittest

import yaml

SRC = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", ".."))
K8S = os.path.join(SRC, "deploy", "k8s")
PORT = 50051  # issue 3: the server's default listen address is 0.0.0.0:50051


def read(*parts):
    with open(os.path.join(SRC, *parts), encoding="utf-8") as f:
        return f.read()


def load_all(*parts):
    return [d for d in yaml.safe_load_all(read(*parts)) if d is not None]


def k8s_objects():
    objs = []
    for name in sorted(os.listdir(K8S)):
        if name.endswith(".yaml") and name != "kustomization.yaml":
            objs += [(name, o) for o in load_all("deploy", "k8s", name)]
    return objs


def one(kind, name=None):
    found = [o for _, o in k8s_objects() if o["kind"] == kind and (name is None or o["metadata"]["name"] == name)]
    assert len(found) == 1, f"expected one {kind} {name or ''}, found {len(found)}"
    return found[0]


def project_version():
    m = re.search(r"project\(slithers\s+VERSION\s+([0-9][0-9.]*)", read("CMakeLists.txt"))
    assert m, "CMakeLists.txt: no project(slithers VERSION ...)"
    return m.group(1)


def dockerfile():
    """Instructions of the final (runtime) stage: list of (INSTRUCTION, argument text)."""
    text = re.sub(r"\\\n", " ", read("Dockerfile"))
    stages, cur = [], None
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        word, _, rest = line.partition(" ")
        word = word.upper()
        if word == "FROM":
            cur = []
            stages.append(cur)
        if cur is not None:
            cur.append((word, rest.strip()))
    assert len(stages) >= 2, "Dockerfile: expected a multi-stage build"
    return stages


def docker_env(stage):
    env = {}
    for word, rest in stage:
        if word == "ENV":
            for k, v in re.findall(r'(\w+)=("[^"]*"|\S+)', rest):
                env[k] = v.strip('"')
    return env


def image_e2e_image():
    """The image name:tag deploy/image-e2e.sh builds, with ${version} filled in."""
    text = read("deploy", "image-e2e.sh")
    m = re.search(r'podman build[^\n]*(?:\\\n[^\n]*)*?-t\s+"?([A-Za-z0-9./_-]+):\$\{?version\}?', text)
    assert m, "deploy/image-e2e.sh: no `podman build ... -t NAME:${version}`"
    return f"{m.group(1)}:{project_version()}"


def server_default_ports():
    """Every default port the server's sources state (0.0.0.0:N / kDefault...Port = N)."""
    ports = {}
    root = os.path.join(SRC, "server")
    for dirpath, _, files in os.walk(root):
        for f in files:
            if not f.endswith((".cpp", ".hpp", ".h", ".cc")):
                continue
            path = os.path.join(dirpath, f)
            with open(path, encoding="utf-8", errors="replace") as fh:
                text = fh.read()
            for m in re.finditer(r'"(?:0\.0\.0\.0|\[::\]|localhost|127\.0\.0\.1):(\d+)"', text):
                ports.setdefault(int(m.group(1)), []).append(os.path.relpath(path, SRC))
            for m in re.finditer(r"kDefault\w*Port\w*\s*(?:=|\{)\s*(\d+)", text):
                ports.setdefault(int(m.group(1)), []).append(os.path.relpath(path, SRC))
    return ports


def port_of(value, env_name="SLITHERS_LISTEN"):
    m = re.search(r":(\d+)$", str(value))
    assert m, f"{env_name}={value!r} has no port"
    return int(m.group(1))


def env_names_in(*parts):
    """SLITHERS_* names that the C++ sources under the given directories mention."""
    names = set()
    for root, _, files in os.walk(os.path.join(SRC, *parts)):
        for f in files:
            if f.endswith((".cpp", ".hpp")):
                with open(os.path.join(root, f), encoding="utf-8") as fh:
                    names |= set(re.findall(r'"(SLITHERS_[A-Z0-9_]+)"', fh.read()))
    return names


def server_env_names():
    return env_names_in("server")


def client_env_names():
    return env_names_in("client")


def pod_spec():
    return one("Deployment")["spec"]["template"]["spec"]


def server_container():
    cs = [c for c in pod_spec()["containers"] if c["name"] == "server"]
    assert len(cs) == 1, "Deployment: one container named server"
    return cs[0]


def container_env(c):
    return {e["name"]: e.get("value") for e in c.get("env", [])}


class ServerDefault(unittest.TestCase):
    def test_server_sources_default_to_50051(self):
        ports = server_default_ports()
        self.assertTrue(ports, "server/ states no default listen address")
        self.assertEqual(set(ports), {PORT}, f"default ports in server/: {ports}")

    def test_server_grace_fits_the_pod_grace_period(self):
        graces = set()
        for dirpath, _, files in os.walk(os.path.join(SRC, "server")):
            for f in files:
                if f.endswith((".cpp", ".hpp", ".h")):
                    with open(os.path.join(dirpath, f), encoding="utf-8", errors="replace") as fh:
                        graces.update(float(g) for g in re.findall(r"\bgrace_seconds\s*=\s*([0-9.]+)", fh.read()))
        self.assertTrue(graces, "server/ states no default grace_seconds")
        tgps = pod_spec()["terminationGracePeriodSeconds"]
        self.assertEqual(graces, {float(docker_env(dockerfile()[-1])["SLITHERS_GRACE_SECONDS"])})
        self.assertLess(max(graces), tgps)


class Dockerfile(unittest.TestCase):
    def setUp(self):
        self.stages = dockerfile()
        self.rt = self.stages[-1]
        self.words = [w for w, _ in self.rt]

    def args(self, word):
        return [rest for w, rest in self.rt if w == word]

    def test_bases_are_bookworm(self):
        text = read("Dockerfile")
        self.assertIn("debian:bookworm-slim", text)
        self.assertRegex(text, r"debian:bookworm\b(?!-)")

    def test_expose_matches_server_port(self):
        self.assertEqual(self.args("EXPOSE"), [str(PORT)])

    def test_env_listen_port(self):
        env = docker_env(self.rt)
        self.assertEqual(port_of(env["SLITHERS_LISTEN"]), PORT)
        self.assertEqual(env["SLITHERS_MODEL_DIR"], "/var/lib/slithers/models")
        self.assertIn("SLITHERS_GRACE_SECONDS", env)

    def test_user_is_numeric_non_root(self):
        (user,) = self.args("USER")
        uid = user.split(":")[0]
        self.assertTrue(uid.isdigit() and int(uid) != 0, user)

    def test_model_volume(self):
        (vol,) = self.args("VOLUME")
        self.assertIn("/var/lib/slithers/models", vol)

    def test_healthcheck_uses_slithers_health_on_the_listen_port(self):
        (hc,) = self.args("HEALTHCHECK")
        self.assertIn("slithers health", hc)
        self.assertTrue("${SLITHERS_LISTEN##*:}" in hc or f":{PORT}" in hc, hc)

    def test_stopsignal_and_entrypoint(self):
        self.assertEqual(self.args("STOPSIGNAL"), ["SIGTERM"])
        (ep,) = self.args("ENTRYPOINT")
        self.assertEqual(json.loads(ep), ["/usr/local/bin/slithers-server"])

    def test_runtime_stage_copies_only_the_two_binaries(self):
        copies = [r for w, r in self.rt if w == "COPY" and "--from=" in r]
        self.assertEqual(len(copies), 1, copies)
        srcs = copies[0].split()[1:-1]
        self.assertEqual(sorted(os.path.basename(s) for s in srcs), ["slithers", "slithers-server"])

    def test_both_stages_use_install_deps(self):
        runs = [" ".join(r for w, r in st if w == "RUN") for st in self.stages]
        self.assertIn("install-deps.sh build", runs[0])
        self.assertIn("install-deps.sh runtime", runs[-1])
        self.assertIn("-DSLITHERS_BUILD_TESTS=OFF", runs[0])

    def test_dockerignore_keeps_build_and_git_out(self):
        lines = {ln.strip().rstrip("/") for ln in read(".dockerignore").splitlines()}
        self.assertIn("build", lines)
        self.assertIn(".git", lines)

    def test_runtime_packages_exist_in_install_deps(self):
        text = read("scripts", "install-deps.sh")
        m = re.search(r"^runtime=\(([^)]*)\)", text, re.M)
        self.assertIsNotNone(m)
        pkgs = m.group(1).split()
        for needed in ("libgrpc++1.51", "libprotobuf32", "libnlopt-cxx0", "libspdlog1.10", "libfmt9"):
            self.assertIn(needed, pkgs)
        self.assertFalse([p for p in pkgs if p.endswith("-dev")], "no -dev package at runtime")


class Image(unittest.TestCase):
    def test_image_e2e_builds_the_version_of_cmake(self):
        self.assertEqual(image_e2e_image(), f"slithers:{project_version()}")

    def test_every_manifest_image_is_the_built_image(self):
        want = image_e2e_image()
        dep = pod_spec()
        for c in dep["containers"] + dep.get("initContainers", []):
            self.assertEqual(c["image"], want, c["name"])
        compose = yaml.safe_load(read("deploy", "compose.yaml"))
        for name, svc in compose["services"].items():
            self.assertEqual(svc["image"], want, f"compose service {name}")

    def test_kustomization_pins_the_tag(self):
        k = yaml.safe_load(read("deploy", "k8s", "kustomization.yaml"))
        name, tag = image_e2e_image().split(":")
        self.assertEqual([(i["name"], i.get("newTag")) for i in k["images"]], [(name, tag)])


class Kubernetes(unittest.TestCase):
    def test_kustomization_lists_every_manifest(self):
        k = yaml.safe_load(read("deploy", "k8s", "kustomization.yaml"))
        files = sorted(f for f in os.listdir(K8S) if f.endswith(".yaml") and f != "kustomization.yaml")
        self.assertEqual(sorted(k["resources"]), files)

    def test_container_port_and_probes_agree(self):
        c = server_container()
        ports = {p["name"]: p["containerPort"] for p in c["ports"]}
        self.assertEqual(ports, {"grpc": PORT})
        for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
            self.assertIn(probe, c)
            self.assertEqual(c[probe]["grpc"]["port"], PORT, probe)
        self.assertEqual(port_of(container_env(c)["SLITHERS_LISTEN"]), PORT)

    def test_services_target_the_container_port(self):
        labels = one("Deployment")["spec"]["template"]["metadata"]["labels"]
        c = server_container()
        named = {p["name"]: p["containerPort"] for p in c["ports"]}
        headless = one("Service", "slithers-headless")["spec"]
        plain = one("Service", "slithers")["spec"]
        self.assertEqual(headless.get("clusterIP"), "None")
        self.assertIn(plain.get("type", "ClusterIP"), ("ClusterIP",))
        self.assertNotEqual(plain.get("clusterIP"), "None")
        for spec in (headless, plain):
            for k, v in spec["selector"].items():
                self.assertEqual(labels.get(k), v)
            (p,) = spec["ports"]
            self.assertEqual(p["port"], PORT)
            target = p.get("targetPort", p["port"])
            self.assertEqual(named.get(target, target), PORT)

    def test_three_replicas_non_root_read_only(self):
        dep = one("Deployment")
        self.assertEqual(dep["spec"]["replicas"], 3)
        selector = dep["spec"]["selector"]["matchLabels"].items()
        self.assertEqual(selector - dep["spec"]["template"]["metadata"]["labels"].items(), set())
        pod = pod_spec()
        (user,) = [r for w, r in dockerfile()[-1] if w == "USER"]
        self.assertTrue(pod["securityContext"]["runAsNonRoot"])
        self.assertEqual(str(pod["securityContext"]["runAsUser"]), user.split(":")[0])
        for c in pod["containers"] + pod.get("initContainers", []):
            sc = c["securityContext"]
            self.assertTrue(sc["readOnlyRootFilesystem"], c["name"])
            self.assertFalse(sc["allowPrivilegeEscalation"], c["name"])
            self.assertIn("requests", c["resources"], c["name"])
            self.assertIn("limits", c["resources"], c["name"])

    def test_grace_period_covers_the_server_grace(self):
        pod = pod_spec()
        env = container_env(server_container())
        grace = int(env.get("SLITHERS_GRACE_SECONDS") or docker_env(dockerfile()[-1])["SLITHERS_GRACE_SECONDS"])
        tgps = pod["terminationGracePeriodSeconds"]
        self.assertGreaterEqual(tgps - grace, 3, f"terminationGracePeriodSeconds {tgps} vs server grace {grace}")
        self.assertLessEqual(tgps, 60)

    def test_model_dir_is_writable_and_fed_by_the_configmap(self):
        pod = pod_spec()
        vols = {v["name"]: v for v in pod["volumes"]}
        c = server_container()
        model_dir = container_env(c)["SLITHERS_MODEL_DIR"]
        self.assertEqual(model_dir, docker_env(dockerfile()[-1])["SLITHERS_MODEL_DIR"])
        (mount,) = [m for m in c["volumeMounts"] if m["mountPath"] == model_dir]
        self.assertIn("emptyDir", vols[mount["name"]])
        cm_name = one("ConfigMap")["metadata"]["name"]
        cm_vols = [n for n, v in vols.items() if v.get("configMap", {}).get("name") == cm_name]
        self.assertEqual(len(cm_vols), 1)
        init = pod["initContainers"][0]
        init_mounts = {m["name"]: m["mountPath"] for m in init["volumeMounts"]}
        self.assertEqual(init_mounts.get(mount["name"]), model_dir)
        self.assertIn(cm_vols[0], init_mounts)
        self.assertIn(init_mounts[cm_vols[0]], " ".join(init["command"]))

    def test_auth_tokens_come_from_a_secret_file_never_a_literal(self):
        pod = pod_spec()
        c = server_container()
        env = container_env(c)
        self.assertNotIn("SLITHERS_AUTH_TOKEN", env, "a token must not be a literal in the manifest")
        token_file = env["SLITHERS_AUTH_TOKEN_FILE"]
        vols = {v["name"]: v for v in pod["volumes"]}
        (mount,) = [m for m in c["volumeMounts"] if token_file.startswith(m["mountPath"].rstrip("/") + "/")]
        self.assertTrue(mount.get("readOnly"))
        secret = vols[mount["name"]]["secret"]
        self.assertFalse(secret.get("optional", False), "without the Secret, writes would be open")
        self.assertEqual(secret.get("defaultMode", 0o644) & 0o007, 0, "tokens must not be world-readable")
        self.assertIn(env.get("SLITHERS_AUTH_SCOPE", "writes"), ("writes", "all"))

    def test_limits_are_set_and_connection_age_lets_new_pods_get_clients(self):
        env = container_env(server_container())
        for name in ("SLITHERS_MAX_PLAN_SECONDS", "SLITHERS_MAX_TRACK_SECONDS", "SLITHERS_MAX_CONNECTION_AGE_SECONDS",
                     "SLITHERS_MAX_CONNECTION_AGE_GRACE_SECONDS", "SLITHERS_MAX_CONCURRENT_PLANS"):
            self.assertGreater(float(env[name]), 0, name)
        self.assertGreaterEqual(float(env["SLITHERS_MAX_CONNECTION_AGE_GRACE_SECONDS"]),
                                float(env["SLITHERS_MAX_TRACK_SECONDS"]),
                                "an aged connection must not cut Track sessions before their own ceiling")
        for name in env:
            self.assertIn(name, server_env_names(), f"{name} is not an environment variable the server reads")
        # The in-flight memory budget must leave room in the container for the rest of the process.
        memory = server_container()["resources"]["limits"]["memory"]
        self.assertTrue(memory.endswith("Mi"), memory)
        self.assertLessEqual(int(env["SLITHERS_MAX_INFLIGHT_BYTES"]), int(memory[:-2]) * 2**20 // 2,
                             "SLITHERS_MAX_INFLIGHT_BYTES: at most half the container's memory limit")

    def test_tls_overlay_mounts_the_certificates_and_probes_over_tls(self):
        ops = yaml.safe_load(read("deploy", "k8s-tls", "tls-patch.yaml"))
        env = {o["value"]["name"]: o["value"]["value"] for o in ops if o["path"].endswith("/env/-")}
        (mount,) = [o["value"] for o in ops if o["path"].endswith("/volumeMounts/-")]
        (vol,) = [o["value"] for o in ops if o["path"].endswith("/volumes/-")]
        self.assertEqual(mount["name"], vol["name"])
        self.assertTrue(mount.get("readOnly"))
        self.assertEqual(vol["secret"].get("defaultMode", 0o644) & 0o007, 0)
        for name in ("SLITHERS_TLS_CERT", "SLITHERS_TLS_KEY", "SLITHERS_TLS_CA"):
            self.assertTrue(env[name].startswith(mount["mountPath"] + "/"), name)
        for name in env:
            self.assertIn(name, server_env_names() | client_env_names(), name)
        probes = {o["path"].rsplit("/", 1)[1]: o["value"] for o in ops if o["path"].endswith("Probe")}
        self.assertEqual(sorted(probes), ["livenessProbe", "readinessProbe", "startupProbe"])
        for name, probe in probes.items():
            cmd = probe["exec"]["command"]
            self.assertEqual(cmd[:2], ["/usr/local/bin/slithers", "health"], name)
            self.assertEqual(port_of(cmd[cmd.index("--server") + 1]), PORT, name)

    def test_hpa_scales_the_deployment_on_cpu(self):
        hpa = one("HorizontalPodAutoscaler")
        dep = one("Deployment")
        self.assertEqual(hpa["apiVersion"], "autoscaling/v2")
        self.assertEqual(hpa["spec"]["scaleTargetRef"]["name"], dep["metadata"]["name"])
        self.assertEqual(hpa["spec"]["scaleTargetRef"]["kind"], "Deployment")
        self.assertLessEqual(hpa["spec"]["minReplicas"], dep["spec"]["replicas"])
        self.assertGreater(hpa["spec"]["maxReplicas"], hpa["spec"]["minReplicas"])
        (metric,) = hpa["spec"]["metrics"]
        self.assertEqual(metric["resource"]["name"], "cpu")

    def test_pdb_selects_the_pods_and_leaves_room(self):
        pdb = one("PodDisruptionBudget")
        labels = one("Deployment")["spec"]["template"]["metadata"]["labels"]
        self.assertEqual(pdb["apiVersion"], "policy/v1")
        for k, v in pdb["spec"]["selector"]["matchLabels"].items():
            self.assertEqual(labels.get(k), v)
        self.assertLess(pdb["spec"]["minAvailable"], one("Deployment")["spec"]["replicas"])


def proto_messages():
    """message name -> {json field name: (type, repeated)}; enum name -> values, from the .proto."""
    text = re.sub(r"//[^\n]*", "", read("proto", "slithers", "v1", "planner.proto"))
    messages, enums = {}, {}
    for m in re.finditer(r"\bmessage\s+(\w+)\s*\{([^{}]*)\}", text):
        fields = {}
        for f in re.finditer(r"(repeated\s+|optional\s+)?([\w.]+)\s+(\w+)\s*=\s*\d+\s*;", m.group(2)):
            camel = re.sub(r"_([a-z0-9])", lambda x: x.group(1).upper(), f.group(3))
            fields[camel] = (f.group(2), (f.group(1) or "").strip() == "repeated")
        messages[m.group(1)] = fields
    for e in re.finditer(r"\benum\s+(\w+)\s*\{([^{}]*)\}", text):
        enums[e.group(1)] = set(re.findall(r"(\w+)\s*=\s*\d+", e.group(2)))
    return messages, enums


class ConfigMapModels(unittest.TestCase):
    def check(self, value, type_name, messages, enums, where):
        scalars = {"double": (int, float), "float": (int, float), "string": str, "bool": bool,
                   "uint32": int, "int32": int, "uint64": (int, str), "int64": (int, str)}
        if type_name in scalars:
            self.assertIsInstance(value, scalars[type_name], where)
        elif type_name in enums:
            self.assertIn(value, enums[type_name], where)
        else:
            self.assertIn(type_name, messages, where)
            self.assertIsInstance(value, dict, where)
            for k, v in value.items():
                self.assertIn(k, messages[type_name], f"{where}.{k}: not a field of {type_name}")
                t, rep = messages[type_name][k]
                if rep:
                    self.assertIsInstance(v, list, f"{where}.{k}")
                    for i, item in enumerate(v):
                        self.check(item, t, messages, enums, f"{where}.{k}[{i}]")
                else:
                    self.check(v, t, messages, enums, f"{where}.{k}")

    def test_each_file_is_a_robot_model_in_protobuf_json(self):
        self.assertTrue(os.path.exists(os.path.join(SRC, "proto", "slithers", "v1", "planner.proto")), "no proto")
        messages, enums = proto_messages()
        cm = one("ConfigMap")
        self.assertTrue(cm["data"])
        for key, text in cm["data"].items():
            model = json.loads(text)
            self.assertEqual(key, model["name"] + ".json")
            self.assertRegex(model["name"], r"^[A-Za-z0-9_.-]{1,64}$")
            self.check(model, "RobotModel", messages, enums, key)
            bases = {"BASE_KIND_FIXED": 0, "BASE_KIND_DIFFERENTIAL_DRIVE": 2, "BASE_KIND_HOLONOMIC": 3}
            base = bases[model["baseKind"]]
            self.assertEqual(len(model["variables"]), base + len(model["joints"]), key)
            q = model["home"]["orientation"]
            self.assertAlmostEqual(sum(q[c] ** 2 for c in "wxyz"), 1.0, places=12)
            for j in model["joints"]:
                w = [j["screw"]["omega"].get(c, 0.0) for c in "xyz"]
                self.assertAlmostEqual(sum(x * x for x in w), 1.0, places=12)


class Compose(unittest.TestCase):
    def setUp(self):
        self.c = yaml.safe_load(read("deploy", "compose.yaml"))
        self.server = self.c["services"]["server"]

    def test_server_port_health_volume_restart(self):
        s = self.server
        self.assertTrue(any(str(p).endswith(f":{PORT}") for p in s["ports"]), s["ports"])
        self.assertEqual(port_of(s["environment"]["SLITHERS_LISTEN"]), PORT)
        test = " ".join(s["healthcheck"]["test"])
        self.assertIn("slithers health", test)
        self.assertIn(f":{PORT}", test)
        self.assertTrue(any(v.endswith(":/var/lib/slithers/models") for v in s["volumes"]))
        self.assertIn(s["restart"], ("always", "unless-stopped", "on-failure"))
        grace = int(s["environment"]["SLITHERS_GRACE_SECONDS"])
        self.assertGreater(int(str(s["stop_grace_period"]).rstrip("s")), grace)

    def test_client_waits_for_a_healthy_server(self):
        clients = [s for n, s in self.c["services"].items() if n != "server"]
        self.assertEqual(len(clients), 1)
        (cl,) = clients
        self.assertEqual(cl["depends_on"]["server"]["condition"], "service_healthy")
        self.assertIn("plan", cl["command"])
        self.assertIn(f"server:{PORT}", cl["command"])
        self.assertEqual(str(cl.get("restart", "no")), "no")


def kustomize():
    kubectl = shutil.which("kubectl")
    if not kubectl:
        print("kubectl not found (scripts/install-deps.sh test installs Debian's kubernetes-client)")
        return 1
    env = dict(os.environ, KUBECONFIG=os.devnull)
    out = subprocess.run([kubectl, "kustomize", K8S], capture_output=True, text=True, env=env, timeout=60)
    if out.returncode != 0:
        print(out.stderr)
        return 1
    kinds = sorted(f"{d['kind']}/{d['metadata']['name']}" for d in yaml.safe_load_all(out.stdout) if d)
    want = sorted(f"{o['kind']}/{o['metadata']['name']}" for _, o in k8s_objects())
    print("rendered:", ", ".join(kinds))
    if kinds != want:
        print("expected:", ", ".join(want))
        return 1
    # The TLS overlay renders the same objects, its server container with exec probes only.
    out = subprocess.run([kubectl, "kustomize", os.path.join(SRC, "deploy", "k8s-tls")], capture_output=True,
                         text=True, env=env, timeout=60)
    if out.returncode != 0:
        print(out.stderr)
        return 1
    docs = [d for d in yaml.safe_load_all(out.stdout) if d]
    if sorted(f"{d['kind']}/{d['metadata']['name']}" for d in docs) != want:
        print("deploy/k8s-tls renders other objects than deploy/k8s")
        return 1
    (dep,) = [d for d in docs if d["kind"] == "Deployment"]
    server = dep["spec"]["template"]["spec"]["containers"][0]
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        if set(server[probe]) & {"grpc", "httpGet", "tcpSocket"} or "exec" not in server[probe]:
            print(f"deploy/k8s-tls: {probe} must be an exec probe only, got {server[probe]}")
            return 1
    print("deploy/k8s-tls renders with exec probes")
    return 0


if __name__ == "__main__":
    if "--kustomize" in sys.argv:
        sys.exit(kustomize())
    unittest.main(argv=[sys.argv[0], "-v"])
