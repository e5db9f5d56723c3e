def read_run(directory):
    raise NotImplementedError
