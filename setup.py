# setuptools driving the project's CMake build (python/CMakeLists.txt): the extension vtmotion._vtmotion
# is the CMake target vtmotion_python; the shipped model goes into the package as vtmotion/data.
# VTMOTION_BUILD_DIR=<a configured build folder with -DVTMOTION_PYTHON=ON> reuses that build instead of a
# fresh one (the tests do, so the library is not compiled twice). VTMOTION_JOBS sets the build's jobs.
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target_dir = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve().parent
        build = os.environ.get("VTMOTION_BUILD_DIR")
        jobs = os.environ.get("VTMOTION_JOBS", "2")
        if build:
            build = pathlib.Path(build).resolve()
        else:
            build = pathlib.Path(self.build_temp).resolve() / "cmake"
            args = ["-DVTMOTION_PYTHON=ON", "-DVTMOTION_BUILD_TESTS=OFF", "-DVTMOTION_BUILD_BENCH=OFF",
                    "-DCMAKE_BUILD_TYPE=Release", f"-DPython3_EXECUTABLE={sys.executable}"]
            if shutil.which("ninja"):
                args += ["-G", "Ninja"]
            if shutil.which("ccache"):
                args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build)] + args)
        subprocess.check_call(["cmake", "--build", str(build), "--target", "vtmotion_python", "-j", jobs])
        built = build / "python" / "vtmotion"
        target_dir.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built / os.path.basename(self.get_ext_fullpath(ext.name)), self.get_ext_fullpath(ext.name))
        shutil.copytree(built / "data", target_dir / "data", dirs_exist_ok=True)


setup(
    packages=["vtmotion"],
    package_dir={"": "python"},
    package_data={"vtmotion": ["*.pyi", "py.typed", "data/*.json"]},
    ext_modules=[CMakeExtension("vtmotion._vtmotion")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build/setuptools"}},
    zip_safe=False,
)
