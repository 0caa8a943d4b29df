"""Prints the MillipedeParams and WorldParams blocks of python/millipede/_core.pyi from the
compiled module's field lists (run after adding a field, paste into the stub; the test
tests/python/test_stubs.py checks that the stub and the module agree)."""

import millipede as mp

TYPES = {"integrator": "IntegratorName", "backend": "BackendName"}


def block(cls, doc):
    inst = cls()
    out = [f"class {cls.__name__}:", f'    """{doc}"""', ""]
    for name, fdoc in cls.fields():
        value = getattr(inst, name)
        typ = TYPES.get(name, type(value).__name__)
        out += [f"    {name}: {typ}", f'    """{fdoc}"""']
    out += ["", "    def __init__(", "        self,", "        *,"]
    for name, _ in cls.fields():
        value = getattr(inst, name)
        typ = TYPES.get(name, type(value).__name__)
        out.append(f"        {name}: {typ} = {value!r},")
    out += [
        "    ) -> None: ...",
        "    def validate(self) -> None: ...",
        "    def to_dict(self) -> dict[str, Any]: ...",
        f"    def replace(self, **changes: Any) -> {cls.__name__}: ...",
        "    @staticmethod",
        "    def fields() -> list[tuple[str, str]]: ...",
        "",
    ]
    return "\n".join(out)


print(block(mp.MillipedeParams, "Parameters of one millipede: body, legs, gait. Units SI; index 0 is the head."))
print(block(mp.WorldParams, "Parameters of a world: time step, integrator, gravity and ground. Units SI, z up."))
