"""Correspondence methods: initializers, refiners, the stage pipeline, and one subpackage per published baseline."""
