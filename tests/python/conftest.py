import os

os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_addoption(parser):
    parser.addoption(
        "--long",
        action="store_true",
        default=False,
        help="long fuzz profile: >= 600 cases per property of test_fuzz.py (>= 10^4 in all)",
    )


def pytest_configure(config):
    if config.getoption("--long"):
        os.environ["MILLIPEDE_FUZZ_LONG"] = "1"
