# Copyright 2026 The symlabel_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Build and install symlabel_ros (ament_python)."""

from glob import glob

from setuptools import Extension, find_packages, setup

package_name = 'symlabel_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['models/*.pt', 'models/*.md', 'data/*']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/config', glob('config/*')),
        ('share/' + package_name + '/models', glob(package_name + '/models/*.pt')),
    ],
    # The compiled GRU loops: a plain C library loaded with ctypes (engines/gru_loops.py;
    # -fno-trapping-math lets GCC vectorise more freely, results unchanged);
    # without a C compiler the package still works, on numpy loops.
    ext_modules=[Extension(package_name + '.engines._gru_loops',
                           [package_name + '/engines/gru_loops.c'],
                           extra_compile_args=['-O3', '-fno-trapping-math', '-Wno-psabi'],
                           optional=True)],
    install_requires=['numpy', 'setuptools', 'threadpoolctl'],
    zip_safe=False,
    maintainer='The symlabel_ros Authors',
    maintainer_email='maintainers@symlabel-ros.invalid',
    description='Human motion forecasting with symbolic labels for ROS 2.',
    license='Apache-2.0',
    # The ament_python template's: colcon test runs pytest when the test extra names it
    # (setuptools ignores tests_require now, and colcon then falls back to unittest).
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'symlabel_node = symlabel_ros.ros.node_main:main',
            'symlabel_guard = symlabel_ros.ros.guard:main',
            'symlabel_replay = symlabel_ros.ros.replay:main',
            'symlabel_bag = symlabel_ros.ros.bag:main',
            'symlabel_demo = symlabel_ros.ros.demo:main',
            'symlabel_train = symlabel_ros.training:main',
            'symlabel_eval = symlabel_ros.evaluation.cli:main',
            'symlabel_bench = symlabel_ros.bench.cli:main',
        ],
    },
)
