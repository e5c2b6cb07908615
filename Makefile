# ahc: the two commands a newcomer needs are `make demo` and `make test` (see README.md).
# Both run the set-up first; it installs into .deps/ and is a no-op when already done.

CARGO ?= cargo
OUT ?= runs/demo

.PHONY: setup build demo test bench clean-deps

setup:
	@scripts/setup.sh

build: setup
	$(CARGO) build --release -p ahc

## The main job on the built-in defaults: the whole pipeline on the cpu preset (about 20 min on
## 2 cores: teachers, distillation, fine-tuning, evaluation) with a report in runs/demo.
demo: build
	target/release/ahc demo --force --out $(OUT)

## The test suite (real simulator, no mocks): the set-up scripts' fresh-machine path, the robot
## runtime's dependency graph (no MuJoCo, burn or MPI), then the workspace's tests.
test: setup
	scripts/tests/setup-paths.sh
	CARGO=$(CARGO) scripts/tests/lean-runtime.sh
	$(CARGO) test --workspace --release

## Benchmarks: the batched simulator against the bare mj_step floor.
bench: build
	target/release/ahc bench sim

clean-deps:
	rm -rf .deps
