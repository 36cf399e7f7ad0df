# yuna loco-manipulation: the yuna locomotion recipe with the loco-manipulation retargeting spec
# (paper Table 5). The tracker settings are shared; override any section here.
name: yuna_locomanip
extends: yuna_locomotion.yaml
task: yuna_locomanip
