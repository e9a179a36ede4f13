# The controller examples: fit the paper's finger, export it as C, build and run a 1 kHz loop.
#   make run                      the gripper's loop (controller.c): a header with a gripper (--gripper-base-gap-mm)
#   make run-shape                the shape's loop (shape_loop.c): a header without a gripper, as any finger exports
#   make run OUT=/tmp/x DAK=dak   (outputs elsewhere; another dak)
ROOT ?= ../..
DAK  ?= $(ROOT)/.venv/bin/dak
OUT  ?= build
CC   ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic

.PHONY: run run-shape clean

run: $(OUT)/controller
	$(OUT)/controller

$(OUT)/model.json: $(ROOT)/data/table2_angles.csv $(ROOT)/data/geometry.json
	mkdir -p $(OUT)
	$(DAK) fit $(ROOT)/data/table2_angles.csv --geometry $(ROOT)/data/geometry.json -o $@

$(OUT)/dak_model.h: $(OUT)/model.json
	$(DAK) export $< --lang c -o $@ --gripper-base-gap-mm 100

$(OUT)/controller: controller.c $(OUT)/dak_model.h
	$(CC) $(CFLAGS) -I$(OUT) controller.c -o $@ -lm

run-shape: $(OUT)/shape_loop
	$(OUT)/shape_loop

$(OUT)/dak_shape.h: $(OUT)/model.json
	$(DAK) export $< --lang c -o $@

$(OUT)/shape_loop: shape_loop.c $(OUT)/dak_shape.h
	$(CC) $(CFLAGS) -I$(OUT) shape_loop.c -o $@ -lm

clean:
	rm -rf build
