# conda / mamba / Binder environment. Keep in step with pyproject.toml
# (tests/test_packaging.py checks that both list the same packages).
name: discrete-actions
channels:
  - conda-forge
dependencies:
  # An exact X.Y: Binder (repo2docker) matches its base environment to it, and the notebooks'
  # outputs were recorded on 3.11. pyproject.toml allows >=3.10.
  - python=3.11
  - pip
  - numpy>=1.24
  - scipy>=1.10
  - numba>=0.58
  - pymunk>=6.6
  - matplotlib>=3.7
  - tslearn>=0.6
  - scikit-learn>=1.2  # the summary-feature baseline (discrete_actions/baselines.py)
  - jupyterlab>=4.0
  - ipywidgets>=8.0
  - joblib>=1.4
  # the sweep extra (.[sweep]): the Dask backend, the progress bar, to_frame()
  - dask>=2024.1
  - distributed>=2024.1
  - tqdm>=4.60
  - pandas>=2.0
  # tests
  - pytest>=7.4
  - nbval>=0.10
  - hypothesis>=6.80
  - ruff>=0.4
  - mypy>=1.8
  - nbformat>=5.9
  - nbclient>=0.8
  # a precaution: ipykernel 7.x can drop a shell reply and sit idle (ipykernel#1554)
  - ipykernel>=6.25,<7
  - playwright-python>=1.40  # conda-forge's name for PyPI's playwright
  # the course book (tools/build_book.py): nbconvert, maths as MathML, the PDF read back
  - nbconvert>=7.16
  - latex2mathml>=3.77
  - pypdfium2>=4.30
  - pip:
      # from PyPI: writes the Dockerfile Binder would build (tests/test_binder.py)
      - jupyter-repo2docker>=2024.7
      # from PyPI: notebook 11 and the pddl command (the PDDL parser, the planner pyperplan)
      - pddl>=0.4
      - pyperplan>=2.1
      - -e .
