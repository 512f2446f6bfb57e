#!/usr/bin/env python3
"""Static checks of the deployment files: they parse, and the Dockerfile,
compose, Envoy and Kubernetes agree on ports, image, user, flags and drain
time; the image holds the install tree, so its server finds its tables.
Usage: check_deploy.py REPO_ROOT"""

import pathlib
import re
import sys
import unittest

import yaml

ROOT = pathlib.Path(sys.argv.pop(1) if len(sys.argv) > 1 else ".").resolve()
DEPLOY = ROOT / "deploy"


def load_yaml(path):
    with open(path) as f:
        return list(yaml.safe_load_all(f))


def k8s_docs():
    docs = {}
    kustomization = load_yaml(DEPLOY / "k8s" / "kustomization.yaml")[0]
    for name in kustomization["resources"]:
        for doc in load_yaml(DEPLOY / "k8s" / name):
            docs[(doc["kind"], doc["metadata"]["name"])] = doc
    return kustomization, docs


def dockerfile():
    text = (ROOT / "Dockerfile").read_text()
    # The runtime stage is the last FROM.
    return text, text[text.rindex("\nFROM "):]


def server_flags():
    source = (ROOT / "server" / "main.cc").read_text()
    return set(re.findall(r"ABSL_FLAG\([^,]+,\s*(\w+),", source))


class DeployFilesTest(unittest.TestCase):
    def setUp(self):
        self.kustomization, self.docs = k8s_docs()
        self.deployment = self.docs[("Deployment", "kplan")]
        self.pod = self.deployment["spec"]["template"]["spec"]
        self.container = self.pod["containers"][0]
        self.flags = self.docs[("ConfigMap", "kplan-flags")]["data"]
        self.compose = load_yaml(DEPLOY / "compose.yaml")[0]
        self.envoy = load_yaml(DEPLOY / "envoy" / "envoy.yaml")[0]
        self.docker_all, self.docker = dockerfile()
        self.port = int(re.search(r"^EXPOSE (\d+)", self.docker, re.M).group(1))

    def test_every_yaml_file_parses(self):
        for path in sorted(DEPLOY.rglob("*.yaml")):
            with self.subTest(path=str(path.relative_to(ROOT))):
                self.assertTrue(load_yaml(path))

    def test_ports_agree(self):
        env_port = re.search(r"FLAGS_port=(\d+)", self.docker).group(1)
        self.assertEqual(int(env_port), self.port)
        self.assertEqual(int(self.flags["FLAGS_port"]), self.port)
        ports = {p["name"]: p["containerPort"] for p in self.container["ports"]}
        self.assertEqual(ports["grpc"], self.port)
        for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
            with self.subTest(probe=probe):
                self.assertEqual(self.container[probe]["grpc"]["port"], self.port)
        for name in ("kplan", "kplan-headless"):
            service = self.docs[("Service", name)]["spec"]
            self.assertEqual(service["ports"][0]["targetPort"], "grpc")
            self.assertEqual(service["ports"][0]["port"], self.port)
        kplan = self.compose["services"]["kplan"]
        self.assertEqual(int(kplan["environment"]["FLAGS_port"]), self.port)
        self.assertIn(str(self.port), kplan["expose"])
        cluster = self.envoy["static_resources"]["clusters"][0]
        address = cluster["load_assignment"]["endpoints"][0]["lb_endpoints"][0][
            "endpoint"]["address"]["socket_address"]
        self.assertEqual(address["port_value"], self.port)
        self.assertEqual(address["address"], "kplan")  # the compose service
        self.assertIn("grpc_health_check", cluster["health_checks"][0])

    def test_metrics_port_agrees(self):
        metrics = re.search(r"FLAGS_metrics_port=(\d+)", self.docker).group(1)
        self.assertRegex(self.docker, re.compile(rf"^EXPOSE .*\b{metrics}\b", re.M))
        self.assertEqual(self.flags["FLAGS_metrics_port"], metrics)
        ports = {p["name"]: p["containerPort"] for p in self.container["ports"]}
        self.assertEqual(ports["metrics"], int(metrics))
        annotations = self.deployment["spec"]["template"]["metadata"]["annotations"]
        self.assertEqual(annotations["prometheus.io/port"], metrics)

    def test_images_agree(self):
        image = self.kustomization["images"][0]
        self.assertEqual(self.container["image"], image["name"])
        self.assertEqual(self.compose["services"]["kplan"]["image"],
                         f'{image["newName"]}:{image["newTag"]}')

    def test_user_is_the_images_non_root_user(self):
        uid = int(re.search(r"^USER (\d+)", self.docker, re.M).group(1))
        self.assertNotEqual(uid, 0)
        self.assertEqual(self.pod["securityContext"]["runAsUser"], uid)
        self.assertTrue(self.pod["securityContext"]["runAsNonRoot"])

    def test_grace_period_outlasts_prestop_and_drain(self):
        prestop = self.container["lifecycle"]["preStop"]["exec"]["command"]
        self.assertEqual(prestop[0], "sleep")
        drain = float(self.flags["FLAGS_drain_seconds"])
        self.assertGreater(self.pod["terminationGracePeriodSeconds"],
                           float(prestop[1]) + drain)
        compose = self.compose["services"]["kplan"]
        grace = int(compose["stop_grace_period"].rstrip("s"))
        self.assertGreater(grace, float(compose["environment"]["FLAGS_drain_seconds"]))

    def test_flags_from_environment_exist_and_are_read(self):
        entrypoint = re.search(r"--tryfromenv=([\w,]+)", self.docker).group(1)
        read_from_env = set(entrypoint.split(","))
        self.assertLessEqual(read_from_env, server_flags())
        used = set(self.flags) | set(self.compose["services"]["kplan"]["environment"])
        for key in used:
            with self.subTest(key=key):
                self.assertTrue(key.startswith("FLAGS_"))
                self.assertIn(key[len("FLAGS_"):], read_from_env)

    def test_memory_bounds_fit_the_container_limit(self):
        # What the server can hold at once: every search at its budget, both
        # caches full, the kept search chunks, and the shipped tables.
        f = self.flags
        held = (int(f["FLAGS_max_concurrent_searches"]) * int(f["FLAGS_max_memory_bytes"])
                + int(f["FLAGS_dp_cache_bytes"]) + int(f["FLAGS_complexity_cache_bytes"])
                + int(f["FLAGS_arena_pool_bytes"]))
        tables = sum(p.stat().st_size for p in (ROOT / "data" / "ctm").glob("*.kctm"))
        limit = self.container["resources"]["limits"]["memory"]
        self.assertTrue(limit.endswith("Gi"), limit)
        self.assertLess(held + tables, int(limit[:-2]) << 30)
        # The server's own bound admits every search at once and fits too.
        bound = int(f["FLAGS_max_server_memory_bytes"])
        self.assertLessEqual(held, bound)
        self.assertLess(bound + tables, int(limit[:-2]) << 30)

    def test_selectors_and_targets_match(self):
        labels = self.deployment["spec"]["template"]["metadata"]["labels"]
        for kind, name in (("Service", "kplan"), ("Service", "kplan-headless")):
            selector = self.docs[(kind, name)]["spec"]["selector"]
            self.assertLessEqual(selector.items(), labels.items())
        pdb = self.docs[("PodDisruptionBudget", "kplan")]["spec"]["selector"]
        self.assertLessEqual(pdb["matchLabels"].items(), labels.items())
        hpa = self.docs[("HorizontalPodAutoscaler", "kplan")]["spec"]
        self.assertEqual(hpa["scaleTargetRef"]["name"], "kplan")
        self.assertEqual(self.docs[("Service", "kplan-headless")]["spec"]["clusterIP"], "None")

    def test_image_holds_the_install_tree(self):
        # The builder stages `cmake --install` in a prefix that the runtime
        # stage copies whole: bin/ and share/kplan/ctm/ stay side by side,
        # which is where kplan-server looks for its tables.
        builder = self.docker_all[:-len(self.docker)]
        stage = re.search(r"cmake --install /build --prefix (\S+)", builder)
        self.assertIsNotNone(stage, "the builder does not run cmake --install")
        copy = re.search(r"^COPY --from=builder %s/? (\S+)$"
                         % re.escape(stage.group(1)), self.docker, re.M)
        self.assertIsNotNone(copy, "the runtime stage does not copy the stage")
        self.assertIn(copy.group(1).rstrip("/"), ("/usr/local", "/usr"))
        entrypoint = re.search(r'^ENTRYPOINT \["([^"]+)"', self.docker, re.M)
        self.assertEqual(entrypoint.group(1), "kplan-server")  # on PATH
        # No table folder is compiled in or passed: the default finds them.
        self.assertNotIn("KPLAN_CTM_DIR", self.docker_all)
        self.assertNotIn("/usr/share/kplan", self.docker_all)
        instructions = "\n".join(line for line in self.docker.splitlines()
                                 if not line.lstrip().startswith("#"))
        self.assertNotIn("--ctm_dir", instructions)
        used = dict(self.flags)
        used.update(self.compose["services"]["kplan"]["environment"])
        self.assertNotIn("FLAGS_ctm_dir", used)
        self.assertNotIn("FLAGS_allow_no_tables", used)
        for path in sorted(DEPLOY.rglob("*.yaml")):
            with self.subTest(path=str(path.relative_to(ROOT))):
                text = path.read_text()
                self.assertNotIn("--ctm_dir", text)
                self.assertNotIn("--allow_no_tables", text)

    def test_healthcheck_uses_kplan_health(self):
        self.assertRegex(self.docker, r"HEALTHCHECK .*\n?.*kplan health")


if __name__ == "__main__":
    unittest.main(verbosity=2)
