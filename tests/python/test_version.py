from importlib.metadata import version

import millipede as mp
from millipede import _core


def test_version_is_the_cpp_library_version_and_the_package_version():
    assert mp.__version__ == _core.__version__
    assert mp.__version__ == version("millipede")
    assert mp.__version__.count(".") == 2
