%YAML:1.0
----for
----formasightline-floor-modemasightline-floor-model
