#!/usr/bin/env bash
# The bad-input corpus through the GUI's loaders (issue 12): see bad_input_corpus.sh.
LOADERS=gui exec bash "$(dirname "$0")/bad_input_corpus.sh"
