#!/usr/bin/env python3
"""Static checks of the sharded CTM build on Kubernetes (deploy/k8s/ctm-build,
docs/ctm-build.md): the kustomization renders (with kubectl when it has
kustomize >= 4.1, and always with the small renderer below, which must agree
with it); the shard Job is Indexed with one index per shard of its command;
the Jobs run the server's image with the server's securityContext, on the
shared volume, with flags that kplan-ctm defines; the image holds kplan-ctm;
and tools/ctm/build_sharded.sh runs the same shard command.
Usage: check_ctm_build.py REPO_ROOT"""

import copy
import json
import pathlib
import re
import shutil
import subprocess
import sys
import unittest

import yaml

ROOT = pathlib.Path(sys.argv.pop(1) if len(sys.argv) > 1 else ".").resolve()
K8S = ROOT / "deploy" / "k8s"
CTM_BUILD = K8S / "ctm-build"
TWIN = ROOT / "tools" / "ctm" / "build_sharded.sh"
SHARD_JOB = "kplan-ctm-shards"
MERGE_JOB = "kplan-ctm-merge"
# What the renderer below implements; the kustomization must use no more.
RENDERED_KEYS = {"apiVersion", "kind", "resources", "configMapGenerator",
                 "replacements", "images"}


def load_yaml(path):
    with open(path) as f:
        return [d for d in yaml.safe_load_all(f) if d is not None]


def read_env_file(path):
    data = {}
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        key, sep, value = line.partition("=")
        if not sep:
            raise ValueError(f"{path}: not KEY=VALUE: {line}")
        data[key] = value
    return data


def get_path(doc, path):
    for part in path.split("."):
        doc = doc[part]
    return doc


def set_path(doc, path, value):
    *parents, last = path.split(".")
    for part in parents:
        doc = doc[part]
    old = doc.get(last)
    # kustomize keeps the target's type: "8" into an integer field is 8.
    doc[last] = int(value) if isinstance(old, int) else value


def pod_specs(doc):
    if doc["kind"] in ("Job", "Deployment"):
        yield doc["spec"]["template"]["spec"]


def apply_images(docs, images):
    for doc in docs:
        for pod in pod_specs(doc):
            for c in pod["containers"]:
                for image in images:
                    if c["image"].split(":")[0] == image["name"]:
                        c["image"] = "%s:%s" % (image.get("newName", image["name"]),
                                                image.get("newTag", "latest"))


def render(folder):
    """What `kubectl kustomize folder` gives for the keys in RENDERED_KEYS,
    with generated ConfigMaps under their names without the hash suffix."""
    k = load_yaml(folder / "kustomization.yaml")[0]
    docs = []
    for name in k.get("resources", []):
        docs += load_yaml(folder / name)
    for gen in k.get("configMapGenerator", []):
        data = {}
        for env in gen.get("envs", []):
            data.update(read_env_file(folder / env))
        cm = {"apiVersion": "v1", "kind": "ConfigMap",
              "metadata": {"name": gen["name"]}, "data": data}
        labels = gen.get("options", {}).get("labels")
        if labels:
            cm["metadata"]["labels"] = dict(labels)
        docs.insert(0, cm)
    by_id = {(d["kind"], d["metadata"]["name"]): d for d in docs}
    for r in k.get("replacements", []):
        src = r["source"]
        value = get_path(by_id[(src["kind"], src["name"])], src["fieldPath"])
        for target in r["targets"]:
            sel = target["select"]
            for path in target["fieldPaths"]:
                set_path(by_id[(sel["kind"], sel["name"])], path, value)
    apply_images(docs, k.get("images", []))
    return by_id


def kubectl():
    """kubectl when it has kustomize >= 4.1 (replacements, as deploy/k8s's
    labels need), else None and why."""
    path = shutil.which("kubectl")
    if not path:
        return None, "no kubectl on PATH"
    out = subprocess.run([path, "version", "--client", "-o", "json"],
                         capture_output=True, text=True)
    try:
        version = json.loads(out.stdout).get("kustomizeVersion", "")
    except ValueError:
        version = ""
    m = re.match(r"v(\d+)\.(\d+)", version)
    if not m or (int(m.group(1)), int(m.group(2))) < (4, 1):
        return None, f"{path} has kustomize {version or 'older than v4'}, needs >= v4.1"
    return path, None


def kubectl_render(path, folder):
    out = subprocess.run([path, "kustomize", str(folder)], capture_output=True,
                         text=True, timeout=120)
    if out.returncode != 0:
        raise AssertionError(f"kubectl kustomize {folder} failed:\n{out.stderr}")
    docs = [d for d in yaml.safe_load_all(out.stdout) if d is not None]
    # Drop the generated ConfigMaps' hash suffixes, and the references to them.
    hashed = {}
    for d in docs:
        if d["kind"] == "ConfigMap":
            base = re.sub(r"-[a-z0-9]{10}$", "", d["metadata"]["name"])
            hashed[d["metadata"]["name"]] = base
            d["metadata"]["name"] = base
    for d in docs:
        for pod in pod_specs(d):
            for c in pod["containers"]:
                for source in c.get("envFrom", []):
                    ref = source.get("configMapRef")
                    if ref and ref["name"] in hashed:
                        ref["name"] = hashed[ref["name"]]
    return {(d["kind"], d["metadata"]["name"]): d for d in docs}, out.stderr


def build_command(script, program="kplan-ctm"):
    """The flags of the `PROGRAM build` command in a shell script, with the
    script's line continuations joined."""
    joined = script.replace("\\\n", " ")
    m = re.search(r"^\s*(?:exec |setsid )?%s build (.*)" % re.escape(program),
                  joined, re.M)
    return m.group(1) if m else None


def flags_of(command):
    return re.findall(r"(?<![\w-])--(\w+)", command)


def kplan_ctm_flags():
    flags = set()
    for source in sorted((ROOT / "tools" / "ctm").glob("*.cc")):
        flags |= set(re.findall(r"ABSL_FLAG\([^,]+,\s*(\w+),", source.read_text()))
    return flags


class CtmBuildManifestsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.kustomization = load_yaml(CTM_BUILD / "kustomization.yaml")[0]
        cls.docs = render(CTM_BUILD)
        cls.params = read_env_file(CTM_BUILD / "params.env")
        cls.shards = int(cls.params["SHARDS"])
        cls.job = cls.docs[("Job", SHARD_JOB)]
        cls.merge = cls.docs[("Job", MERGE_JOB)]
        server_k = load_yaml(K8S / "kustomization.yaml")[0]
        server = {(d["kind"], d["metadata"]["name"]): d
                  for name in server_k["resources"] for d in load_yaml(K8S / name)}
        cls.server = copy.deepcopy(server[("Deployment", "kplan")])
        apply_images([cls.server], server_k.get("images", []))
        cls.server_pod = cls.server["spec"]["template"]["spec"]

    def pod(self, job):
        return job["spec"]["template"]["spec"]

    def container(self, job):
        containers = self.pod(job)["containers"]
        self.assertEqual(len(containers), 1)
        return containers[0]

    def script(self, job):
        c = self.container(job)
        self.assertEqual(c["command"], ["/bin/sh", "-c"])
        self.assertEqual(len(c["args"]), 1)
        return c["args"][0]

    def test_renders_with_kubectl_like_the_renderer(self):
        path, why = kubectl()
        if path is None:
            self.skipTest(why)
        docs, stderr = kubectl_render(path, CTM_BUILD)
        self.assertEqual(stderr.strip(), "", "kubectl kustomize warns")
        self.assertEqual(sorted(docs), sorted(self.docs))
        for key, doc in docs.items():
            with self.subTest(resource=key):
                self.assertEqual(doc, self.docs[key])
        # The service's own manifests render too.
        for folder in (K8S, ROOT / "deploy" / "k8s-tls"):
            with self.subTest(folder=str(folder.relative_to(ROOT))):
                kubectl_render(path, folder)

    def test_kustomization_is_apart_from_the_service(self):
        self.assertLessEqual(set(self.kustomization), RENDERED_KEYS)
        service = load_yaml(K8S / "kustomization.yaml")[0]
        self.assertNotIn("ctm-build", " ".join(service["resources"]))
        self.assertEqual(self.kustomization["images"],
                         service["images"], "the server's image, named alike")

    def test_job_is_indexed_with_one_index_per_shard(self):
        spec = self.job["spec"]
        self.assertEqual(spec["completionMode"], "Indexed")
        self.assertEqual(spec["completions"], self.shards)
        self.assertGreaterEqual(spec["parallelism"], 1)
        self.assertLessEqual(spec["parallelism"], spec["completions"])
        self.assertEqual(spec["parallelism"], int(self.params["PARALLELISM"]))
        self.assertGreaterEqual(spec["backoffLimitPerIndex"], 1)
        self.assertNotIn("backoffLimit", spec)  # per index instead
        self.assertEqual(spec["podReplacementPolicy"], "Failed")
        self.assertEqual(self.pod(self.job)["restartPolicy"], "Never")
        command = build_command(self.script(self.job))
        self.assertIsNotNone(command)
        shard = re.search(r'--shard "\$(\w+)/\$(\w+)"', command)
        self.assertIsNotNone(shard, command)
        script = self.script(self.job)
        self.assertRegex(script, r'\bi="\$JOB_COMPLETION_INDEX"')
        self.assertEqual(shard.group(1), "i")
        self.assertEqual(shard.group(2), "SHARDS")

    def test_stopped_and_preempted_pods_are_retried(self):
        rules = self.job["spec"]["podFailurePolicy"]["rules"]
        name = self.container(self.job)["name"]
        actions = {}
        for rule in rules:
            for cond in rule.get("onPodConditions", []):
                actions[cond["type"]] = rule["action"]
            codes = rule.get("onExitCodes")
            if codes:
                self.assertEqual(codes["containerName"], name)
                self.assertEqual(codes["operator"], "In")
                for code in codes["values"]:
                    actions[code] = rule["action"]
        self.assertEqual(actions["DisruptionTarget"], "Ignore")
        self.assertEqual(actions[75], "Ignore")  # stopped, checkpoint written
        self.assertEqual(actions[2], "FailIndex")  # usage: would fail again
        self.assertNotIn(0, actions)
        self.assertNotIn(1, actions)  # errors count towards the retries
        grace = self.pod(self.job)["terminationGracePeriodSeconds"]
        self.assertGreaterEqual(grace, 30)

    def test_flags_exist_in_kplan_ctm(self):
        known = kplan_ctm_flags()
        command = build_command(self.script(self.job))
        used = flags_of(command)
        self.assertEqual(len(used), len(set(used)), "a flag given twice")
        for flag in used:
            with self.subTest(flag=flag):
                self.assertIn(flag, known)
        for flag in ("states", "symbols", "samples", "first_sample", "seed",
                     "max_steps", "max_length", "threads", "shard",
                     "checkpoint", "out"):
            self.assertIn(flag, used)
        self.assertRegex(command, r"--threads 1\b")
        merges = re.findall(r"kplan-ctm merge (.*)", self.script(self.merge))
        self.assertTrue(merges)
        for merge in merges:
            for flag in flags_of(merge):
                self.assertIn(flag, known)

    def test_scripts_use_only_the_parameters(self):
        params = set(self.params)
        for job in (self.job, self.merge):
            with self.subTest(job=job["metadata"]["name"]):
                script = self.script(job)
                # The kubelet expands $(NAME) and $$ in args: none here.
                self.assertNotIn("$(", script)
                self.assertNotIn("$$", script)
                env_from = self.container(job)["envFrom"]
                self.assertEqual(env_from, [{"configMapRef": {"name": "kplan-ctm-build"}}])
                self.assertIn(("ConfigMap", "kplan-ctm-build"), self.docs)
                upper = set(re.findall(r"\$\{?([A-Z][A-Z0-9_]*)", script))
                self.assertLessEqual(upper, params | {"JOB_COMPLETION_INDEX"})
        used = set(re.findall(r"\$\{?([A-Z][A-Z0-9_]*)", self.script(self.job)))
        replaced = {r["source"]["fieldPath"].split(".")[-1]
                    for r in self.kustomization["replacements"]}
        self.assertEqual(params, (used - {"JOB_COMPLETION_INDEX"}) | replaced,
                         "a parameter nothing reads")
        for key in ("STATES", "SYMBOLS", "SAMPLES", "SEED", "SHARDS",
                    "MAX_STEPS", "MAX_LENGTH", "FIRST_SAMPLE"):
            self.assertRegex(self.params[key], r"^\d+$", key)

    def test_parameters_make_a_valid_build(self):
        chunk = 65536  # kplan-ctm's chunk of machines
        p = {k: v for k, v in self.params.items() if re.match(r"^\d+$", v)}
        self.assertEqual(int(p["FIRST_SAMPLE"]) % chunk, 0)
        chunks = -(-int(p["SAMPLES"]) // chunk)
        self.assertLessEqual(self.shards, chunks, "more shards than chunks")
        self.assertLessEqual(int(p["PARALLELISM"]), self.shards)
        self.assertRegex(self.params["CHECKPOINT_INTERVAL"], r"^\d+(s|m|h)$")

    def test_shard_files_are_on_the_shared_volume(self):
        pvcs = {name for kind, name in self.docs if kind == "PersistentVolumeClaim"}
        self.assertEqual(len(pvcs), 1)
        pvc = self.docs[("PersistentVolumeClaim", pvcs.pop())]
        self.assertIn("ReadWriteMany", pvc["spec"]["accessModes"])
        paths = {
            SHARD_JOB: ["/data/shards/shard-$i.kctm", "/data/shards/shard-$i.ckpt.kctm"],
            MERGE_JOB: ["/data/shards/shard-$i.kctm", "/data/merge/", "/data/table.kctm"],
        }
        for job in (self.job, self.merge):
            name = job["metadata"]["name"]
            with self.subTest(job=name):
                volumes = {v["name"]: v for v in self.pod(job)["volumes"]}
                mounts = self.container(job)["volumeMounts"]
                self.assertEqual(len(mounts), 1)
                mount = mounts[0]
                claim = volumes[mount["name"]]["persistentVolumeClaim"]["claimName"]
                self.assertEqual(claim, pvc["metadata"]["name"])
                self.assertFalse(mount.get("readOnly", False))
                script = self.script(job)
                for path in paths[name]:
                    self.assertIn(path, script)
                    self.assertTrue(path.startswith(mount["mountPath"] + "/"))

    def test_merge_waits_and_takes_every_shard(self):
        self.assertTrue(self.merge["spec"]["suspend"])
        script = self.script(self.merge)
        self.assertIn('while [ "$i" -lt "$SHARDS" ]', script)
        self.assertIn('set -- "$@" "$f"', script)
        self.assertIn('kplan-ctm merge "$@" --out /data/table.kctm', script)

    def test_image_is_the_servers(self):
        image = self.server_pod["containers"][0]["image"]
        for job in (self.job, self.merge):
            with self.subTest(job=job["metadata"]["name"]):
                c = self.container(job)
                self.assertEqual(c["image"], image)
                self.assertEqual(c["imagePullPolicy"],
                                 self.server_pod["containers"][0]["imagePullPolicy"])

    def test_image_holds_kplan_ctm(self):
        # The Jobs run kplan-ctm from the server's image: the builder builds
        # it and stages its install component next to the runtime one.
        text = (ROOT / "Dockerfile").read_text()
        builder = text[:text.rindex("\nFROM ")]
        self.assertRegex(builder, r"--target [^\n]*\bkplan-ctm\b")
        stage = re.search(r"cmake --install /build --prefix (\S+) --component runtime",
                          builder).group(1)
        self.assertRegex(builder, r"cmake --install /build --prefix %s --component tools"
                         % re.escape(stage))
        cmake = (ROOT / "CMakeLists.txt").read_text()
        self.assertRegex(cmake, r"install\(TARGETS kplan-ctm\s+RUNTIME DESTINATION "
                                r"\$\{CMAKE_INSTALL_BINDIR\} COMPONENT tools\)")

    def test_security_context_is_the_servers(self):
        server_container = self.server_pod["containers"][0]
        for job in (self.job, self.merge):
            with self.subTest(job=job["metadata"]["name"]):
                pod = self.pod(job)["securityContext"]
                self.assertLessEqual(self.server_pod["securityContext"].items(),
                                     pod.items())
                # Plus fsGroup, for the volume, in the server's group.
                self.assertEqual(pod["fsGroup"], pod["runAsGroup"])
                self.assertEqual(self.container(job)["securityContext"],
                                 server_container["securityContext"])

    def test_one_core_per_pod_and_guaranteed(self):
        self.assertRegex(build_command(self.script(self.job)), r"--threads 1\b")
        for job in (self.job, self.merge):
            with self.subTest(job=job["metadata"]["name"]):
                r = self.container(job)["resources"]
                self.assertEqual(r["requests"], r["limits"])
                self.assertEqual(r["limits"]["cpu"], "1")

    def test_local_twin_runs_the_same_shard_command(self):
        twin = TWIN.read_text()
        job = build_command(self.script(self.job))
        local = build_command(twin, '"$kplan_ctm"')
        self.assertIsNotNone(local, "build_sharded.sh runs no kplan-ctm build")
        local_flags = set(flags_of(local))
        # The sample's flags come from the command line, in build_args or pass.
        arm = re.search(r"((?:--\w+\|)*--\w+)\)\s*opt\[\$flag\]=\$value", twin)
        self.assertIsNotNone(arm, "build_sharded.sh passes no flags through")
        passed = {f[2:] for f in arm.group(1).split("|")}
        for flag in flags_of(job):
            with self.subTest(flag=flag):
                self.assertIn(flag, local_flags | passed)
        self.assertRegex(local, r"--threads 1\b")
        self.assertIn('--shard "$i/$shards"', local)
        self.assertIn('"$work/shard-$i.ckpt.kctm"', local)
        self.assertIn('"$work/shard-$i.kctm"', local)


if __name__ == "__main__":
    unittest.main(verbosity=2)
