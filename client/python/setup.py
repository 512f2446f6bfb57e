"""Build steps of the kplan-client distribution (metadata: pyproject.toml).

The gRPC and protobuf modules of kplan.v1 are generated here, at build time,
from the API's .proto files, and never committed: `build_py` runs protoc with
grpc_python_plugin over every proto/kplan/v1/*.proto into the build tree, as
the package `kplan.v1` (planning_pb2.py, planner_pb2_grpc.py, ... and .pyi
type stubs), next to `kplan_client`.

Where the .proto files come from:
  - $KPLAN_PROTO_DIR when set (a folder holding kplan/v1/*.proto);
  - in a source distribution (it has PKG-INFO): its own proto/ folder, which
    `sdist` copies in;
  - in a kplan checkout: ../../proto, relative to this file.

The tools: $PROTOC or `protoc` on PATH, and $GRPC_PYTHON_PLUGIN or
`grpc_python_plugin` on PATH (Debian: protobuf-compiler and
protobuf-compiler-grpc). Use the protoc that matches the protobuf runtime.
"""

import os
import pathlib
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

try:
    from setuptools.errors import SetupError
except ImportError:  # setuptools < 59
    from distutils.errors import DistutilsSetupError as SetupError

HERE = pathlib.Path(__file__).resolve().parent
# The proto package and so the Python package of the generated modules.
API = ("kplan", "v1")


def find_proto_dir():
    """The folder holding kplan/v1/*.proto; raises SetupError naming the
    places looked at when there is none."""
    if os.environ.get("KPLAN_PROTO_DIR"):
        candidates = [("$KPLAN_PROTO_DIR",
                       pathlib.Path(os.environ["KPLAN_PROTO_DIR"]))]
    elif (HERE / "PKG-INFO").exists():
        candidates = [("the source distribution", HERE / "proto")]
    else:
        candidates = [("the kplan checkout", HERE.parent.parent / "proto")]
    for _, folder in candidates:
        if sorted(folder.joinpath(*API).glob("*.proto")):
            return folder.resolve()
    looked = ", ".join("%s (%s)" % (str(folder.joinpath(*API)), why)
                       for why, folder in candidates)
    raise SetupError(
        "kplan-client: no .proto files of the kplan.v1 API in %s. Build the "
        "package from a kplan checkout (client/python, with the API in "
        "../../proto), from a source distribution made by `setup.py sdist` "
        "(it carries proto/), or set KPLAN_PROTO_DIR to a folder holding "
        "kplan/v1/*.proto." % looked)


def find_tool(env, name, debian_package):
    wanted = os.environ.get(env) or name
    tool = shutil.which(wanted)
    if not tool:
        why = ("$%s=%s is not an executable" % (env, wanted)
               if os.environ.get(env) else "not on PATH")
        raise SetupError(
            "kplan-client: %s not found (%s; set %s or put %s on PATH; on "
            "Debian it is in the package %s, which tools/install-deps.sh "
            "installs)" % (name, why, env, name, debian_package))
    return tool


def api_protos(proto_dir):
    """Every .proto of the API, as paths relative to proto_dir (the names
    protoc and the imports inside the files use)."""
    return [p.relative_to(proto_dir).as_posix()
            for p in sorted(proto_dir.joinpath(*API).glob("*.proto"))]


class BuildPyWithStubs(build_py):
    """build_py, then protoc: the kplan.v1 modules go into the build tree."""

    def run(self):
        super().run()
        self._generated = self.generate_stubs()

    def generate_stubs(self):
        proto_dir = find_proto_dir()
        protoc = find_tool("PROTOC", "protoc", "protobuf-compiler")
        plugin = find_tool("GRPC_PYTHON_PLUGIN", "grpc_python_plugin",
                           "protobuf-compiler-grpc")
        protos = api_protos(proto_dir)
        out = pathlib.Path(self.build_lib)
        target = out.joinpath(*API)
        # Modules of protos that were removed since the last build go too.
        if target.exists():
            shutil.rmtree(target)
        target.mkdir(parents=True)
        command = [protoc, "-I", str(proto_dir),
                   "--python_out=" + str(out), "--pyi_out=" + str(out),
                   "--grpc_python_out=" + str(out),
                   "--plugin=protoc-gen-grpc_python=" + plugin] + protos
        self.announce("generating kplan.v1 from %d protos in %s"
                      % (len(protos), proto_dir), level=2)
        run = subprocess.run(command, capture_output=True, text=True)
        if run.returncode != 0:
            raise SetupError("kplan-client: protoc failed (%s):\n%s%s" % (
                " ".join(command), run.stdout, run.stderr))
        generated = sorted(str(p) for p in target.iterdir())
        stems = {pathlib.PurePosixPath(p).stem for p in protos}
        missing = [s for s in stems
                   if not (target / (s + "_pb2.py")).exists()
                   or not (target / (s + "_pb2_grpc.py")).exists()]
        if missing:
            raise SetupError("kplan-client: protoc wrote no module for %s"
                             % ", ".join(sorted(missing)))
        return generated

    def get_outputs(self, include_bytecode=1):
        return super().get_outputs(include_bytecode) + list(
            getattr(self, "_generated", []))


class SdistWithProtos(sdist):
    """sdist, with the .proto files in the archive's proto/ folder, so that
    a wheel built from it needs no checkout."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        proto_dir = find_proto_dir()
        for name in api_protos(proto_dir):
            dest = pathlib.Path(base_dir, "proto", name)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(proto_dir / name, dest)


setup(cmdclass={"build_py": BuildPyWithStubs, "sdist": SdistWithProtos})
