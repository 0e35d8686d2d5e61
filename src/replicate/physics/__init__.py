"""The gear model: parameter layout, compiled fields, backlash functions, the fit."""
